// The elements table: every number reads back as the double that was written.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "output/tables.h"
#include "scratch_directory.h"

namespace radiosity {
namespace {

using ElementsTable = ScratchDirectoryTest<>;

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

TEST_F(ElementsTable, EveryNumberReadsBackAsTheSameDouble) {
  // Values whose shortest text is long, short, tiny, huge, subnormal, negative zero.
  const std::vector<double> values = {0.1,     1.0 / 3.0, 2.0 / 3.0 * 1e-300, 1e300,
                                      5e-324,  -0.0,      123456789.123456789, 0.3319090502194484,
                                      1.0,     -2.5e-8,   std::nextafter(1.0, 2.0),
                                      std::numeric_limits<double>::max()};
  Mesh mesh;
  Solution solution;
  for (size_t i = 0; i < values.size(); ++i) {
    Element e;
    e.surface = static_cast<int>(i) * 1000003;
    const auto at = [&](size_t k) { return values[(i + k) % values.size()]; };
    e.centroid = {at(0), at(1), at(2)};
    e.area = at(3);
    mesh.elements.push_back(e);
    solution.radiosity.push_back({at(4), at(5), at(6)});
  }
  const std::string path = (dir_ / "elements.csv").string();
  OutputFile file(path);
  write_elements_csv(file, mesh, solution);
  commit_output(file);

  std::ifstream in(path);
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(line, "surface,x,y,z,area,r,g,b");
  for (size_t i = 0; i < mesh.elements.size(); ++i) {
    ASSERT_TRUE(std::getline(in, line)) << "row " << i;
    std::stringstream row(line);
    std::string field;
    std::vector<std::string> fields;
    while (std::getline(row, field, ',')) fields.push_back(field);
    ASSERT_EQ(fields.size(), 8u) << line;
    EXPECT_EQ(std::stoll(fields[0]), mesh.elements[i].surface);
    const Element& e = mesh.elements[i];
    const double written[7] = {e.centroid.x, e.centroid.y, e.centroid.z, e.area,
                               solution.radiosity[i].x, solution.radiosity[i].y,
                               solution.radiosity[i].z};
    for (int k = 0; k < 7; ++k) {
      const double read = std::strtod(fields[k + 1].c_str(), nullptr);
      EXPECT_TRUE(same_bits(read, written[k]))
          << "row " << i << " column " << k + 1 << ": wrote " << written[k] << ", read '"
          << fields[k + 1] << "'";
    }
  }
  EXPECT_FALSE(std::getline(in, line));
}

}  // namespace
}  // namespace radiosity
