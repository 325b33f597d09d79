// Reference translation unit for scripts/measure_include_cost.sh: only <Eigen/Dense>.
#include <Eigen/Dense>

int main() {
  Eigen::Matrix3d m = Eigen::Matrix3d::Random();
  return m.determinant() > 10.0 ? 1 : 0;
}
