#include <catch2/catch.hpp>
#include <cstdio>
#include <drl/adapters/yaml_occupancy_grid.hpp>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include "test_support.hpp"

#ifdef DRL_HAVE_PCL
#include <drl/adapters/pcl_io.hpp>
#endif

namespace test_maps {

namespace {

void writeFile(const std::filesystem::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

// A w x h P5 image from a function of (column, row-from-top).
template <class F>
void writePgm(const std::filesystem::path& p, int w, int h, F value) {
  std::ofstream out(p, std::ios::binary);
  out << "P5\n# test image\n" << w << " " << h << "\n255\n";
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) out.put(static_cast<char>(value(c, r)));
  }
}

}  // namespace

TEST_CASE("Jarvis map loads with map_server semantics") {
  DRL_REQUIRE_SHARED(yaml, "datasets/jarvis/i-108_10mm.yaml");
  const drl::OccupancyGrid g = drl::loadOccupancyGrid(yaml);
  CHECK(g.width == 2051);
  CHECK(g.height == 765);
  CHECK(g.resolution == Approx(0.01));
  // Counted independently from the raw PGM bytes with (255 - v) / 255 > 0.65 (6428 cells with
  // value 0), free < 0.196 (value 255) and the rest (value 205) unknown.
  CHECK(g.occupiedCount() == 6428);
  std::size_t free = 0, unknown = 0;
  for (auto c : g.cells) {
    free += c == drl::OccupancyGrid::kFree;
    unknown += c == drl::OccupancyGrid::kUnknown;
  }
  CHECK(free == 1470339);
  CHECK(unknown == 92248);
  const drl::PointCloud cloud = drl::occupiedCellCenters(g);
  CHECK(cloud.size() == 6428);
  for (const auto& p : cloud.points) {
    REQUIRE(p.x() > 0.0f);
    REQUIRE(p.x() < 20.51f);
    REQUIRE(p.y() > 0.0f);
    REQUIRE(p.y() < 7.65f);
  }
}

TEST_CASE("synthetic grid with a rotated origin") {
  const auto dir = drl::test::scratchDir("maps_rotated");
  // 4 x 3 image; the only black (occupied) pixel is at column 3 of the top row, i.e. grid cell
  // (3, 2) after map_server's vertical flip. One grey (unknown) pixel at column 0, bottom row.
  writePgm(dir / "m.pgm", 4, 3, [](int c, int r) {
    if (c == 3 && r == 0) return 0;
    if (c == 0 && r == 2) return 205;
    return 254;
  });
  writeFile(dir / "m.yaml",
            "image: m.pgm\nresolution: 0.5\norigin: [1.0, 2.0, 1.5707963267948966]  # rotated\n"
            "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n");
  const drl::OccupancyGrid g = drl::loadOccupancyGrid((dir / "m.yaml").string());
  REQUIRE(g.width == 4);
  REQUIRE(g.height == 3);
  CHECK(g.at(3, 2) == drl::OccupancyGrid::kOccupied);
  CHECK(g.at(0, 0) == drl::OccupancyGrid::kUnknown);
  CHECK(g.at(1, 1) == drl::OccupancyGrid::kFree);
  const drl::PointCloud cloud = drl::occupiedCellCenters(g);
  REQUIRE(cloud.size() == 1);
  // Cell centre in the grid frame (3.5 * 0.5, 2.5 * 0.5) = (1.75, 1.25), rotated by 90 degrees:
  // (-1.25, 1.75), plus the origin (1, 2).
  CHECK(cloud.points[0].x() == Approx(1.0 - 1.25));
  CHECK(cloud.points[0].y() == Approx(2.0 + 1.75));
  int i = -1, j = -1;
  REQUIRE(g.cellOf(Eigen::Vector2d(-0.25, 3.75), i, j));
  CHECK(i == 3);
  CHECK(j == 2);
  CHECK_FALSE(g.cellOf(Eigen::Vector2d(5.0, 0.0), i, j));
  CHECK(g.valueAt(Eigen::Vector2d(5.0, 0.0)) == drl::OccupancyGrid::kUnknown);

  SECTION("negate inverts the image") {
    writeFile(dir / "n.yaml",
              "image: m.pgm\nresolution: 0.5\norigin: [0, 0, 0]\nnegate: 1\n"
              "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
    const drl::OccupancyGrid n = drl::loadOccupancyGrid((dir / "n.yaml").string());
    CHECK(n.at(3, 2) == drl::OccupancyGrid::kFree);
    CHECK(n.at(1, 1) == drl::OccupancyGrid::kOccupied);
  }
  SECTION("scale mode keeps intermediate values") {
    writeFile(dir / "s.yaml",
              "image: m.pgm\nresolution: 0.5\norigin: [0, 0, 0]\nnegate: 0\nmode: scale\n"
              "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
    const drl::OccupancyGrid s = drl::loadOccupancyGrid((dir / "s.yaml").string());
    CHECK(s.at(0, 0) > 0);
    CHECK(s.at(0, 0) < 100);
  }
}

TEST_CASE("bad map files give errors naming the file") {
  const auto dir = drl::test::scratchDir("maps_bad");
  using Catch::Contains;
  CHECK_THROWS_WITH(drl::loadOccupancyGrid((dir / "absent.yaml").string()),
                    Contains("absent.yaml"));
  writeFile(dir / "noimage.yaml",
            "resolution: 0.1\norigin: [0, 0, 0]\noccupied_thresh: 0.65\nfree_thresh: 0.2\n");
  CHECK_THROWS_WITH(drl::loadOccupancyGrid((dir / "noimage.yaml").string()),
                    Contains("noimage.yaml") && Contains("image"));
  writeFile(dir / "badres.yaml",
            "image: x.pgm\nresolution: abc\norigin: [0, 0, 0]\noccupied_thresh: 0.65\nfree_thresh: "
            "0.2\n");
  CHECK_THROWS_WITH(drl::loadOccupancyGrid((dir / "badres.yaml").string()), Contains("resolution"));
  writeFile(
      dir / "badorigin.yaml",
      "image: x.pgm\nresolution: 0.1\norigin: [0, 0]\noccupied_thresh: 0.65\nfree_thresh: 0.2\n");
  CHECK_THROWS_WITH(drl::loadOccupancyGrid((dir / "badorigin.yaml").string()), Contains("origin"));
  // A key given twice is an error, not one of the two values chosen silently.
  writeFile(dir / "twice.yaml",
            "image: x.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nresolution: 0.05\n"
            "occupied_thresh: 0.65\nfree_thresh: 0.2\n");
  CHECK_THROWS_WITH(drl::loadOccupancyGrid((dir / "twice.yaml").string()),
                    Contains("twice.yaml") && Contains("line 4") && Contains("'resolution'") &&
                        Contains("appears twice"));
  writeFile(dir / "missingimg.yaml",
            "image: nothere.pgm\nresolution: 0.1\norigin: [0, 0, 0]\noccupied_thresh: "
            "0.65\nfree_thresh: 0.2\n");
  CHECK_THROWS_WITH(drl::loadOccupancyGrid((dir / "missingimg.yaml").string()),
                    Contains("nothere.pgm"));
  // Truncated image: header promises 10 x 10, only 20 bytes follow.
  writeFile(dir / "trunc.pgm", "P5\n10 10\n255\n" + std::string(20, '\xff'));
  writeFile(dir / "trunc.yaml",
            "image: trunc.pgm\nresolution: 0.1\norigin: [0, 0, 0]\noccupied_thresh: "
            "0.65\nfree_thresh: 0.2\n");
  CHECK_THROWS_WITH(drl::loadOccupancyGrid((dir / "trunc.yaml").string()),
                    Contains("trunc.pgm") && Contains("truncated"));
  // A header claiming 60000 x 60000 pixels in a 20-byte file is refused before 3.6 GB are
  // reserved for the pixels (it took 10 GB and a minute).
  writeFile(dir / "huge.pgm", "P5\n60000 60000\n255\nabc");
  writeFile(dir / "huge.yaml",
            "image: huge.pgm\nresolution: 0.1\norigin: [0, 0, 0]\noccupied_thresh: "
            "0.65\nfree_thresh: 0.2\n");
  CHECK_THROWS_WITH(drl::loadOccupancyGrid((dir / "huge.yaml").string()),
                    Contains("huge.pgm") && Contains("60000 x 60000") && Contains("holds only 4"));
  writeFile(dir / "notpgm.pgm", "GIF89a....");
  writeFile(dir / "notpgm.yaml",
            "image: notpgm.pgm\nresolution: 0.1\norigin: [0, 0, 0]\noccupied_thresh: "
            "0.65\nfree_thresh: 0.2\n");
  CHECK_THROWS_WITH(drl::loadOccupancyGrid((dir / "notpgm.yaml").string()), Contains("not a PGM"));
}

#ifdef DRL_HAVE_PCL
TEST_CASE("PCD and PLY maps load through PCL IO, with normals") {
  DRL_REQUIRE_SHARED(pcd, "datasets/ship_interior_corner/ship_interior_corner_slam.pcd");
  const drl::PointCloud ship = drl::loadPointCloudFile(pcd);
  CHECK(ship.size() == 34703);
  CHECK(ship.hasNormals());
  DRL_REQUIRE_SHARED(ply, "datasets/asl_arena/flying_arena_map.ply");
  const drl::PointCloud arena = drl::loadPointCloudFile(ply);
  CHECK(arena.size() == 38144);
  CHECK(arena.hasNormals());
  CHECK(arena.normals[0].norm() == Approx(1.0f).epsilon(1e-3));
}

TEST_CASE("corrupt point cloud files give clear errors") {
  const auto dir = drl::test::scratchDir("pcl_bad");
  using Catch::Contains;
  CHECK_THROWS_WITH(drl::loadPointCloudFile((dir / "absent.pcd").string()), Contains("absent.pcd"));
  writeFile(dir / "garbage.pcd", "this is not a point cloud\n");
  CHECK_THROWS_WITH(drl::loadPointCloudFile((dir / "garbage.pcd").string()),
                    Contains("garbage.pcd"));
  writeFile(dir / "trunc.ply",
            "ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\nproperty float y\n"
            "property float z\nend_header\n1 2 3\n4 5\n");
  CHECK_THROWS_WITH(drl::loadPointCloudFile((dir / "trunc.ply").string()), Contains("trunc.ply"));
  writeFile(dir / "map.xyz", "1 2 3\n");
  CHECK_THROWS_WITH(drl::loadPointCloudFile((dir / "map.xyz").string()), Contains("extension"));
}

TEST_CASE("point cloud headers whose counts PCL would trust are refused (found by fuzzing)") {
  // Each of these crashed or exhausted memory inside PCL's readers before drl's checks
  // (tests/fuzz/corpus/fuzz_point_cloud_file/regression_*).
  const auto dir = drl::test::scratchDir("pcl_fuzzed");
  const std::string pcd_fields = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n";
  const std::string two_points =
      pcd_fields + "COUNT 1 1 1\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA binary_compressed\n";
  const std::string ply_vertex = "property float x\nproperty float y\nproperty float z\n";
  const std::string ply_ascii = "ply\nformat ascii 1.0\nelement vertex ";
  const std::string ply_binary = "ply\nformat binary_little_endian 1.0\nelement vertex ";
  const std::string zeros(24, '\0');
  struct Refused {
    const char* file;
    std::string content;
    std::vector<const char*> message;  // each must be in the error, after the file's name
  };
  const Refused cases[] = {
      // COUNT 2^62: SIZE x COUNT wrapped to a few bytes, and PCL's binary reader crashed.
      {"count.pcd",
       pcd_fields + "COUNT 1 1 4611686018427387904\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA binary\n" +
           zeros,
       {"SIZE x COUNT"}},
      // COUNT 2^62 - 1: the product fits, the sum over the fields wrapped (found by fuzz.sh).
      {"sum.pcd",
       pcd_fields + "COUNT 1 1 4611686018427387903\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA binary\n" +
           zeros,
       {"larger than 65536 bytes"}},
      // A control byte in the header sent PCL's reader into an allocation larger than memory.
      {"byte.pcd",
       pcd_fields +
           "COUNT 1 1 1\nWIDTH 2\nHEIGHT 1\nVIEWPOINT 0 \x10 0 1 0 0 0\nPOINTS 2\nDATA binary\n" +
           zeros,
       {"byte.pcd' line 8", "printable ASCII"}},
      // POINTS 2^62 of 12 bytes: the data size wrapped to 0.
      {"points.pcd",
       pcd_fields +
           "WIDTH 4611686018427387904\nHEIGHT 1\nPOINTS 4611686018427387904\nDATA binary\n" + zeros,
       {"overflows"}},
      // binary_compressed whose sizes claim 1.17 GB uncompressed: PCL allocated it twice (found
      // by fuzz.sh); and one whose compressed size runs past the end of the file.
      {"claim.pcd",
       two_points + std::string("\x3c\0\0\0\x18\0\0\x46", 8) + std::string(60, 'a'),
       {"1174405144 bytes uncompressed", "the header 24"}},
      {"short.pcd",
       two_points + std::string("\xff\0\0\0\x18\0\0\0", 8) + std::string(20, 'a'),
       {"compressed data of 255 bytes"}},
      // A list property in the vertex element: PCL's reader aborted on an assertion (fuzz.sh).
      {"list.ply",
       ply_ascii + "1\n" + ply_vertex + "property list uchar int indices\nend_header\n0 0 0 1 7\n",
       {"list property in the vertex element"}},
      // 4 000 000 000 ascii vertices in a 100-byte file: PCL allocated 48 GB.
      {"vertices.ply",
       ply_ascii + "4000000000\n" + ply_vertex + "end_header\n0 0 0\n",
       {"truncated"}},
      // 2^62 binary vertices: the reader crashed.
      {"binary.ply",
       ply_binary + "4611686018427387904\n" + ply_vertex + "end_header\n" + zeros,
       {"element count"}},
      // A negative count, which PCL read as 2^32 - 5 vertices.
      {"negative.ply", ply_binary + "-5\n" + ply_vertex + "end_header\n" + zeros, {"line 3"}},
  };
  for (const Refused& c : cases) {
    INFO(c.file);
    writeFile(dir / c.file, c.content);
    try {
      drl::loadPointCloudFile((dir / c.file).string());
      FAIL("loaded");
    } catch (const drl::Error& e) {
      const std::string what = e.what();
      CHECK_THAT(what, Catch::Contains(c.file));
      for (const char* part : c.message) CHECK_THAT(what, Catch::Contains(part));
    }
  }
  // No vertex, but data lines: an empty cloud (PCL's conversion of no points was undefined
  // behaviour).
  writeFile(dir / "none.ply", ply_ascii + "0\n" + ply_vertex + "end_header\nz 0 0\n1 0 0\n");
  CHECK(drl::loadPointCloudFile((dir / "none.ply").string()).empty());
  // A file that holds what its header says still loads.
  writeFile(dir / "two.ply", ply_ascii + "2\n" + ply_vertex + "end_header\n0 0 0\n1 2 3\n");
  CHECK(drl::loadPointCloudFile((dir / "two.ply").string()).size() == 2u);
}
#endif

}  // namespace test_maps
