// drl.Dataset and drl.ScanReplay: a dataset written by tools/rosbag_to_dataset or the
// simulators, and its laser scans assembled (de-skewed, merged, in the base frame) exactly as
// drl_localize assembles them, so a bag can be replayed in a few lines of Python.

#include <drl/adapters/yaml_config.hpp>
#include <drl/replay/dataset.hpp>
#include <drl/replay/scan_replay.hpp>
#include <memory>
#include <string>
#include <vector>

#include "drl_python.hpp"

namespace drl::python {

namespace {

py::array_t<float> vectorsToArray(const std::vector<Eigen::Vector3f>& pts) {
  py::array_t<float> a({static_cast<py::ssize_t>(pts.size()), py::ssize_t{3}});
  float* out = a.mutable_data();
  for (const auto& q : pts) {
    *out++ = q.x();
    *out++ = q.y();
    *out++ = q.z();
  }
  return a;
}

/// Keeps the dataset alive as long as a replay reads from it.
struct DatasetHandle {
  std::shared_ptr<const Dataset> data;
  std::string directory;
};

struct ScanReplayBinding {
  std::shared_ptr<const Dataset> data;
  std::unique_ptr<ScanReplay> replay;
  std::size_t next = 0;  // input(k) must be called with increasing k
};

}  // namespace

void bindReplay(py::module_& m) {
  py::class_<DatasetHandle>(m, "Dataset",
                            "A drl dataset directory (docs/dataset_format.md): laser scans, "
                            "transforms, odometry, ground truth, cloud streams.")
      .def(py::init([](const py::handle& directory) {
             const std::string dir = py::str(py::module_::import("os").attr("fspath")(directory));
             if (!std::filesystem::is_directory(dir)) {
               PyErr_SetObject(PyExc_FileNotFoundError,
                               py::make_tuple(ENOENT, "dataset directory not found", dir).ptr());
               throw py::error_already_set();
             }
             py::gil_scoped_release release;
             return DatasetHandle{std::make_shared<const Dataset>(readDataset(dir)), dir};
           }),
           py::arg("directory"))
      .def_readonly("directory", &DatasetHandle::directory)
      .def_property_readonly("source", [](const DatasetHandle& d) { return d.data->source; })
      .def_property_readonly("scan_topics",
                             [](const DatasetHandle& d) {
                               std::vector<std::string> t;
                               for (const auto& [topic, s] : d.data->scans) t.push_back(topic);
                               return t;
                             })
      .def_property_readonly("cloud_topics",
                             [](const DatasetHandle& d) {
                               std::vector<std::string> t;
                               for (const auto& [topic, s] : d.data->clouds) t.push_back(topic);
                               return t;
                             })
      .def(
          "scan_count",
          [](const DatasetHandle& d, const std::string& topic) {
            const auto it = d.data->scans.find(topic);
            if (it == d.data->scans.end())
              throw py::key_error("dataset has no scan topic '" + topic + "'");
            return it->second.size();
          },
          py::arg("topic"))
      .def_property_readonly("ground_truth_frame",
                             [](const DatasetHandle& d) { return d.data->ground_truth_frame; })
      .def_property_readonly(
          "ground_truth",
          [](const DatasetHandle& d) {
            // (stamps (N,), poses (N, 4, 4)): empty when the recording has none.
            const Trajectory& gt = d.data->ground_truth;
            py::array_t<double> stamps(static_cast<py::ssize_t>(gt.size()));
            py::array_t<double> poses(
                {static_cast<py::ssize_t>(gt.size()), py::ssize_t{4}, py::ssize_t{4}});
            double* s = stamps.mutable_data();
            double* p = poses.mutable_data();
            for (const StampedPose& g : gt) {
              *s++ = g.stamp;
              for (int r = 0; r < 4; ++r)
                for (int c = 0; c < 4; ++c) *p++ = g.pose.matrix()(r, c);
            }
            return py::make_tuple(stamps, poses);
          },
          "(stamps (N,), poses (N, 4, 4)) of the recorded ground truth")
      .def(
          "load_cloud",
          [](const DatasetHandle& d, const std::string& topic, std::size_t index) {
            if (d.data->clouds.find(topic) == d.data->clouds.end())
              throw py::key_error("dataset has no cloud topic '" + topic + "'");
            StampedCloud c;
            {
              py::gil_scoped_release release;
              d.data->loadCloud(topic, index, c);
            }
            return py::make_tuple(vectorsToArray(c.cloud.points), c.stamp, c.frame_id);
          },
          py::arg("topic"), py::arg("index"),
          "(points (N, 3) float32, stamp, frame_id) of frame `index` of cloud stream `topic`")
      .def(
          "lookup_transform",
          [](const DatasetHandle& d, const std::string& target, const std::string& source,
             double stamp) {
            TransformBuffer tf;
            d.data->fillTransformBuffer(tf);
            return Eigen::Matrix4d(tf.lookup(target, source, stamp).matrix());
          },
          py::arg("target"), py::arg("source"), py::arg("stamp"),
          "source frame in the target frame at `stamp` (4 x 4); drl.TransformError when the "
          "dataset does not cover it");

  py::class_<ScanReplayBinding>(
      m, "ScanReplay",
      "The dataset's laser scans as drl_localize feeds them to the localizer: each primary "
      "scan de-skewed into the base frame at its reference time, other lasers merged, the "
      "odometry at that time.")
      .def(py::init([](const DatasetHandle& d, const py::handle& topics,
                       const std::string& base_frame, const std::string& odom_frame,
                       const py::handle& config, double merge_window) {
             std::vector<std::string> names;
             if (topics.is_none()) {
               for (const auto& [topic, s] : d.data->scans) names.push_back(topic);
             } else if (py::isinstance<py::str>(topics)) {
               names.push_back(topics.cast<std::string>());
             } else {
               names = topics.cast<std::vector<std::string>>();
             }
             ScanAssemblyConfig ac = planarConfigArg(config).assembly;
             ac.target_frame = base_frame;
             ac.fixed_frame = odom_frame;
             auto b = std::make_unique<ScanReplayBinding>();
             b->data = d.data;
             b->replay = std::make_unique<ScanReplay>(*d.data, names, ac);
             b->replay->merge_window = merge_window;
             return b;
           }),
           py::arg("dataset"), py::arg("topics") = py::none(),
           py::arg("base_frame") = "base_footprint", py::arg("odom_frame") = "odom",
           py::arg("config") = py::none(), py::arg("merge_window") = 0.2,
           "topics: a scan topic or a list (the first paces the updates; None: every topic); "
           "config: the parameter file or dict whose assembly section applies.")
      .def("__len__", [](const ScanReplayBinding& b) { return b.replay->size(); })
      .def(
          "scan_stamp",
          [](const ScanReplayBinding& b, std::size_t k) {
            if (k >= b.replay->size())
              throw py::index_error("scan " + std::to_string(k) + " of " +
                                    std::to_string(b.replay->size()));
            return b.replay->scan(k).stamp;
          },
          py::arg("k"), "the stamp of primary scan k as recorded (its first beam)")
      .def(
          "input",
          [](ScanReplayBinding& b, std::size_t k) {
            if (k >= b.replay->size())
              throw py::index_error("scan " + std::to_string(k) + " of " +
                                    std::to_string(b.replay->size()));
            if (k < b.next)
              throw py::value_error("scans are assembled in order: scan " + std::to_string(k) +
                                    " after scan " + std::to_string(b.next - 1));
            b.next = k + 1;
            const ReplayInput in = b.replay->input(k);
            py::dict d;
            d["stamp"] = in.stamp;
            d["points"] = vectorsToArray(in.cloud->points);
            d["odometry"] = Eigen::Matrix4d(in.odometry.matrix());
            d["no_return_ends"] = vectorsToArray(*in.no_return_ends);
            return d;
          },
          py::arg("k"),
          "dict(stamp, points (N, 3) float32 in the base frame, odometry (4 x 4), "
          "no_return_ends (M, 3)); k increasing. drl.TransformError when the odometry does not "
          "cover the scan (the first or last scan of a recording).");
}

}  // namespace drl::python
