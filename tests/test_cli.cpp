// Tests of the `radiosity` command: exit codes, error lines, warnings and the files it writes.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "data/bad_inputs.h"
#include "radiosity_run.h"
#include "scratch_directory.h"

namespace radiosity {
namespace {

namespace fs = std::filesystem;
using test_data::BadInput;
using test_run::contents;

const fs::path kScenes = RADIOSITY_SCENES_DIR;
// Coarse settings that keep a solve of a test scene well under a second.
const std::vector<std::string> kFastSolve = {"--max-edge", "0.25", "--visibility-rays", "2",
                                             "--quiet"};

std::string lowercase(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::vector<std::string> split(const std::string& line, char separator) {
  std::vector<std::string> fields;
  std::istringstream in(line);
  for (std::string field; std::getline(in, field, separator);) fields.push_back(field);
  return fields;
}

// A run that test_run kills for taking too long fails its test.
test_run::Run run_radiosity(const std::vector<std::string>& args, const fs::path& scratch,
                            std::vector<std::string> extra_environment = {}) {
  test_run::Run run = test_run::run_radiosity(args, scratch.string(), std::move(extra_environment));
  if (run.killed) {
    ADD_FAILURE() << "radiosity ran longer than " << test_run::kTimeLimit.count() << " s; killed";
  }
  if (run.exit_code == -1) ADD_FAILURE() << run.err;
  return run;
}

// Exactly one stderr line starts with "error:"; it contains `where` and (if given) `word`.
::testing::AssertionResult one_error_line(const test_run::Run& run, const std::string& where,
                                          const std::string& word = "") {
  std::vector<std::string> errors;
  for (const std::string& line : lines_of(run.err)) {
    if (line.rfind("error: ", 0) == 0) errors.push_back(line);
  }
  if (errors.size() != 1) {
    return ::testing::AssertionFailure() << errors.size() << " 'error:' lines on stderr:\n"
                                         << run.err;
  }
  if (errors[0].find(where) == std::string::npos) {
    return ::testing::AssertionFailure() << "'" << errors[0] << "' does not name '" << where << "'";
  }
  if (lowercase(errors[0]).find(lowercase(word)) == std::string::npos) {
    return ::testing::AssertionFailure() << "'" << errors[0] << "' does not say '" << word << "'";
  }
  return ::testing::AssertionSuccess();
}

// A fresh directory per test; outputs go to its out/ folder, which a failed run must not create
// anything in.
template <typename TestBase>
class CliTest : public ScratchDirectoryTest<TestBase> {
 protected:
  using ScratchDirectoryTest<TestBase>::dir_;

  test_run::Run run(std::vector<std::string> args, std::vector<std::string> environment = {}) {
    return run_radiosity(args, dir_, std::move(environment));
  }

  // A run with the coarse, quiet solve (kFastSolve) after `args`.
  test_run::Run run_fast(std::vector<std::string> args) {
    args.insert(args.end(), kFastSolve.begin(), kFastSolve.end());
    return run(std::move(args));
  }

  // Every output flag, pointing into out/.
  std::vector<std::string> output_flags() const {
    std::vector<std::string> flags = {"--report", (dir_ / "out/report.json").string(), "--elements",
                                      (dir_ / "out/elements.csv").string()};
#if RADIOSITY_HAVE_IMAGES
    flags.insert(flags.end(), {"--image", (dir_ / "out/image.png").string(), "--image",
                               (dir_ / "out/image.exr").string()});
#endif
    return flags;
  }
  // The run with output flags fails with exit code 2 and leaves nothing behind.
  test_run::Run run_failing(std::vector<std::string> args,
                            std::vector<std::string> environment = {}) {
    const std::vector<std::string> outputs = output_flags();
    args.insert(args.end(), outputs.begin(), outputs.end());
    const test_run::Run result = run(args, std::move(environment));
    EXPECT_EQ(result.exit_code, 2) << result.err;
    EXPECT_FALSE(fs::exists(dir_ / "out")) << "a failed run created " << dir_ / "out";
    return result;
  }
  // A failing run of the facing plates with one bad flag (and its value).
  test_run::Run run_with_bad_flag(std::vector<std::string> flag) {
    std::vector<std::string> args = {(kScenes / "facing-plates.json").string()};
    args.insert(args.end(), flag.begin(), flag.end());
    return run_failing(args);
  }
};

using Cli = CliTest<::testing::Test>;
using CliBadInput = CliTest<::testing::TestWithParam<BadInput>>;

// A flag (and its value) that the command must refuse.
struct BadFlag {
  std::string name;  // letters and digits: a test name
  std::vector<std::string> words;
  std::string named;  // what the message must name: the flag at fault
};
void PrintTo(const BadFlag& flag, std::ostream* out) { *out << flag.name; }
using CliBadFlag = CliTest<::testing::TestWithParam<BadFlag>>;

// A flag and values it refuses, each with the name of its case: the message must name the flag.
struct RefusedValues {
  std::string flag;
  std::vector<std::pair<std::string, std::string>> cases;  // name, value
};

std::vector<BadFlag> bad_flags() {
  const RefusedValues refused[] = {
      {"--method", {{"MethodNonsense", "nonsense"}}},
      {"--form-factor", {{"FormFactorNonsense", "nonsense"}}},
      {"--visibility-rays",
       {{"VisibilityRaysNegative", "-1"},
        {"VisibilityRaysTooMany", "5000"},
        {"VisibilityRaysNotANumber", "many"}}},
      {"--max-edge", {{"MaxEdgeZero", "0"}, {"MaxEdgeNegative", "-1"}, {"MaxEdgeNan", "nan"}}},
      {"--tolerance", {{"ToleranceZero", "0"}}},
      {"--image", {{"ImageBmp", "x.bmp"}}},
      {"--width", {{"WidthZero", "0"}}},
      {"--eye", {{"EyeOfTwoNumbers", "1,2"}}},
      {"--backend", {{"BackendUnknown", "cuda"}}},
  };
  std::vector<BadFlag> flags = {{"UnknownFlag", {"--no-such-flag"}, "--no-such-flag"}};
  for (const RefusedValues& values : refused) {
    for (const auto& [name, value] : values.cases) {
      flags.push_back({name, {values.flag, value}, values.flag});
    }
  }
  // What the OpenCL backend refuses: a device it does not have, methods it does not run.
  flags.insert(flags.end(),
               {{"DeviceOutOfRange", {"--backend", "opencl", "--device", "99"}, "--device"},
                {"DeviceUnknown", {"--backend", "opencl", "--device", "zzz"}, "--device"},
                {"GaussSeidelOnOpencl",
                 {"--backend", "opencl", "--method", "gauss-seidel"},
                 "gauss-seidel"},
                {"DirectOnOpencl", {"--backend", "opencl", "--method", "direct"}, "direct"}});
  return flags;
}

TEST_P(CliBadInput, ExitsTwoNamingFileAndLine) {
  const BadInput& input = GetParam();
  write_files(input.files);
  const std::string line = input.error_line > 0 ? ":" + std::to_string(input.error_line) : "";
  const test_run::Run result = run_failing({(dir_ / input.files.front().first).string()});
  EXPECT_TRUE(one_error_line(result, (dir_ / input.error_file).string() + line + ": ", input.word));
}

INSTANTIATE_TEST_SUITE_P(Cli, CliBadInput, ::testing::ValuesIn(test_data::bad_inputs()),
                         [](const auto& info) { return info.param.name; });
INSTANTIATE_TEST_SUITE_P(CliSettings, CliBadInput, ::testing::ValuesIn(test_data::bad_settings()),
                         [](const auto& info) { return info.param.name; });

TEST_F(Cli, MissingSceneFile) {
  const std::string path = (dir_ / "absent.json").string();
  EXPECT_TRUE(one_error_line(run_failing({path}), path + ": ", "No such file"));
}

TEST_F(Cli, UnreadableSceneFile) {
  const fs::path path = write("locked.obj", test_data::kObjHead + "usemtl white\nf 1 2 3\n");
  write("good.mtl", test_data::kGoodMtl);
  ASSERT_EQ(chmod(path.c_str(), 0), 0);
  if (access(path.c_str(), R_OK) == 0) GTEST_SKIP() << "running as root: mode 000 is readable";
  EXPECT_TRUE(one_error_line(run_failing({path.string()}), path.string() + ": ", "ermission"));
}

TEST_F(Cli, DirectoryAsScene) {
  const fs::path path = dir_ / "folder.obj";
  fs::create_directory(path);
  EXPECT_TRUE(one_error_line(run_failing({path.string()}), path.string() + ": ", "directory"));
}

TEST_P(CliBadFlag, ExitsTwoNamingTheFlag) {
  const test_run::Run result = run_with_bad_flag(GetParam().words);
  EXPECT_NE(result.err.find(GetParam().named), std::string::npos) << result.err;
}

INSTANTIATE_TEST_SUITE_P(Cli, CliBadFlag, ::testing::ValuesIn(bad_flags()),
                         [](const auto& info) { return info.param.name; });

TEST_F(Cli, OpenClWithoutDriverExitsTwo) {
  fs::create_directory(dir_ / "no-drivers");
  const test_run::Run result =
      run_failing({(kScenes / "facing-plates.json").string(), "--backend", "opencl"},
                  {"OCL_ICD_VENDORS=" + (dir_ / "no-drivers").string()});
  EXPECT_TRUE(one_error_line(result, "opencl", "no OpenCL device"));
}

TEST_F(Cli, OpenClRunMatchesCpu) {
  nlohmann::json reports[2];
  const char* backends[2] = {"cpu", "opencl"};
  for (int b = 0; b < 2; ++b) {
    const fs::path report = dir_ / (std::string(backends[b]) + ".json");
    const test_run::Run result = run_fast({(kScenes / "facing-plates.json").string(), "--backend",
                                           backends[b], "--report", report.string()});
    if (b == 1 && result.exit_code == 2 &&
        result.err.find("no OpenCL device") != std::string::npos) {
      GTEST_SKIP() << "no OpenCL device: " << result.err;
    }
    ASSERT_EQ(result.exit_code, 0) << result.err;
    reports[b] = nlohmann::json::parse(contents(report));
  }
  EXPECT_EQ(reports[1].value("backend", ""), "opencl");
  EXPECT_EQ(reports[1].value("elements", 0), reports[0].value("elements", 0));
  const double cpu_power = reports[0].value("radiated_power", 0.0);
  EXPECT_NEAR(reports[1].value("radiated_power", 0.0), cpu_power, 1e-4 * cpu_power);
}

TEST_F(Cli, DirectMethodRefusesLargeSceneBeforeBuildingMatrix) {
  // --max-edge 10 cuts the Cornell box (about 550 mm) into some 20000 elements.
  const test_run::Run result =
      run_failing({(kScenes / "cornell-box.json").string(), "--method", "direct", "--max-edge",
                   "10", "--visibility-rays", "1"});
  EXPECT_TRUE(one_error_line(result, "--method direct", "6000"));
  EXPECT_LT(result.seconds, 20.0) << "the refusal should come before the form-factor matrix";
}

TEST_F(Cli, HelpAndVersion) {
  const test_run::Run help = run({"--help"});
  EXPECT_EQ(help.exit_code, 0) << help.err;
  EXPECT_NE(help.out.find("Usage"), std::string::npos) << help.out;
  for (const char* flag : {"--method", "--backend", "--image", "--report", "--elements"}) {
    EXPECT_NE(help.out.find(flag), std::string::npos) << flag;
  }
  const test_run::Run version = run({"--version"});
  EXPECT_EQ(version.exit_code, 0) << version.err;
  EXPECT_NE(version.out.find(RADIOSITY_VERSION), std::string::npos) << version.out;
}

#if RADIOSITY_HAVE_SERVE
// radiosity serve refuses, before it listens, what it cannot do: write files, a port out of
// range, a method without a hierarchy to keep.
TEST_F(Cli, ServeRefusesOutputsPortsOutOfRangeAndOtherMethods) {
  const std::string plates = (kScenes / "facing-plates.json").string();
  const test_run::Run outputs = run({"serve", plates, "--report", (dir_ / "report.json").string()});
  EXPECT_EQ(outputs.exit_code, 2) << outputs.err;
  EXPECT_NE(outputs.err.find("writes no files"), std::string::npos) << outputs.err;
  const test_run::Run port = run({"serve", plates, "--port", "70000"});
  EXPECT_EQ(port.exit_code, 2) << port.err;
  EXPECT_NE(port.err.find("--port"), std::string::npos) << port.err;
  const test_run::Run method = run({"serve", plates, "--method", "jacobi", "--port", "0"});
  EXPECT_EQ(method.exit_code, 2) << method.err;
  EXPECT_NE(method.err.find("--method hierarchical"), std::string::npos) << method.err;
  const test_run::Run help = run({"--help"});
  EXPECT_NE(help.out.find("serve"), std::string::npos) << help.out;
}
#endif

// The defaults --help states (the settings table's text) are the ones a solve takes (the
// solver's constants): a default changed in one place only shows here.
TEST_F(Cli, HelpStatesTheDefaultsASolveTakes) {
  const test_run::Run help = run({"--help"});
  ASSERT_EQ(help.exit_code, 0) << help.err;
  const fs::path report = dir_ / "report.json";
  const test_run::Run solved = run({(kScenes / "facing-plates.json").string(), "--method",
                                    "hierarchical", "--quiet", "--report", report.string()});
  ASSERT_EQ(solved.exit_code, 0) << solved.err;
  const nlohmann::json taken = nlohmann::json::parse(contents(report));
  for (const char* key :
       {"eps", "min_area", "max_depth", "tolerance", "visibility_rays", "receiver_samples"}) {
    std::string flag = std::string("--") + key;
    std::replace(flag.begin(), flag.end(), '_', '-');
    const size_t at = help.out.find(flag + " ");
    ASSERT_NE(at, std::string::npos) << flag;
    const size_t text = help.out.find("(default", at);
    ASSERT_NE(text, std::string::npos) << flag;
    ASSERT_TRUE(taken.contains(key)) << key;
    EXPECT_EQ(std::stod(help.out.substr(text + 8)), taken[key].get<double>()) << flag;
  }
}

TEST_F(Cli, NoEmitterWarnsAndGivesBlackResult) {
  write("dark.mtl", "newmtl grey\nKd 0.5 0.5 0.5\n");
  const fs::path scene = write("dark.obj",
                               "mtllib dark.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                               "usemtl grey\nf 1 2 3 4\n");
  const fs::path csv = dir_ / "elements.csv";
  const test_run::Run result = run_fast({scene.string(), "--elements", csv.string()});
  EXPECT_EQ(result.exit_code, 0) << result.err;
  EXPECT_NE(result.err.find("warning: "), std::string::npos) << result.err;
  EXPECT_NE(result.err.find(scene.string()), std::string::npos) << result.err;
  EXPECT_EQ(result.err.find("error:"), std::string::npos) << result.err;

  const std::vector<std::string> rows = lines_of(contents(csv));
  ASSERT_EQ(rows.size(), 17u);  // header and a 4 x 4 grid
  for (size_t i = 1; i < rows.size(); ++i) {
    const std::vector<std::string> fields = split(rows[i], ',');
    ASSERT_EQ(fields.size(), 8u) << rows[i];
    for (int channel = 5; channel < 8; ++channel) {
      EXPECT_EQ(std::stod(fields[channel]), 0.0) << rows[i];
    }
  }
}

// A lamp and a wall that face away from each other exchange nothing: the solve says so, for the
// full matrix and the hierarchy, and B stays E.
TEST_F(Cli, NoLinksWarnsThatNoLightTravels) {
  write("apart.mtl", "newmtl lamp\nKd 0.5 0.5 0.5\nKe 1 1 1\nnewmtl wall\nKd 0.5 0.5 0.5\n");
  const fs::path scene = write("apart.obj",
                               "mtllib apart.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                               "v 0 0 -1\nv 0 1 -1\nv 1 1 -1\nv 1 0 -1\n"
                               "usemtl lamp\nf 1 2 3 4\nusemtl wall\nf 5 6 7 8\n");
  for (const char* method : {"jacobi", "hierarchical"}) {
    const test_run::Run result = run_fast({scene.string(), "--method", method});
    EXPECT_EQ(result.exit_code, 0) << method << ": " << result.err;
    EXPECT_NE(result.err.find("no light travels between surfaces"), std::string::npos)
        << method << ": " << result.err;
  }
}

// A solve that its iteration cap stops short still writes its outputs (the estimate so far),
// but warns, reports converged false and exits 3, for every method.
TEST_F(Cli, ACapThatStopsTheSolveExitsThree) {
  for (const char* method : {"jacobi", "gauss-seidel", "progressive", "hierarchical"}) {
    const fs::path report = dir_ / (std::string(method) + ".json");
    const test_run::Run result = run({(kScenes / "thesis-box.json").string(), "--method", method,
                                      "--max-iterations", "2", "--report", report.string()});
    EXPECT_EQ(result.exit_code, 3) << method << ": " << result.err;
    EXPECT_NE(result.err.find("warning: "), std::string::npos) << result.err;
    EXPECT_NE(result.err.find("not converged"), std::string::npos) << result.err;
    EXPECT_NE(result.err.find("--max-iterations"), std::string::npos) << result.err;
    const nlohmann::json parsed = nlohmann::json::parse(contents(report));
    EXPECT_EQ(parsed["converged"], false) << method;
    EXPECT_EQ(parsed["iterations"], 2) << method;
  }
  // The default cap leaves room for a bright scene, which converges: exit 0.
  const test_run::Run converged = run({(kScenes / "thesis-box.json").string()});
  EXPECT_EQ(converged.exit_code, 0) << converged.err;
}

#if RADIOSITY_HAVE_IMAGES
// An image module that cannot be loaded stops the run at option checking, before the solve, with
// exit code 2 and nothing written; a run without images does not need it.
TEST_F(Cli, AnImageModuleThatCannotLoadIsRefusedBeforeTheSolve) {
  const std::string missing = (dir_ / "no-such-module.so").string();
  const auto fast = [](std::vector<std::string> args) {
    args.insert(args.end(), kFastSolve.begin(), kFastSolve.end());
    return args;
  };
  const std::string scene = (kScenes / "facing-plates.json").string();
  const std::string report = (dir_ / "out/report.json").string();
  const test_run::Run refused =
      run(fast({scene, "--image", (dir_ / "out/image.png").string(), "--report", report}),
          {"RADIOSITY_IMAGE_MODULE=" + missing});
  EXPECT_EQ(refused.exit_code, 2) << refused.err;
  EXPECT_TRUE(one_error_line(refused, "--image", "cannot load the image module " + missing));
  EXPECT_FALSE(fs::exists(dir_ / "out"));
  const test_run::Run without_images =
      run(fast({scene, "--report", report}), {"RADIOSITY_IMAGE_MODULE=" + missing});
  EXPECT_EQ(without_images.exit_code, 0) << without_images.err;
  EXPECT_TRUE(fs::exists(report));
}

// An output that cannot be written (here a folder stands where the image should go) stops the
// run before any other output appears.
TEST_F(Cli, FailedImageWriteLeavesNoOtherOutput) {
  fs::create_directories(dir_ / "out" / "image.png");  // a folder where the image should go
  const test_run::Run result = run_fast(
      {(kScenes / "facing-plates.json").string(), "--elements",
       (dir_ / "out/elements.csv").string(), "--report", (dir_ / "out/report.json").string(),
       "--image", (dir_ / "out/image.png").string(), "--width", "8", "--height", "8"});
  EXPECT_NE(result.exit_code, 0) << result.err;
  EXPECT_TRUE(one_error_line(result, "image.png"));
  EXPECT_FALSE(fs::exists(dir_ / "out/elements.csv"));
  EXPECT_FALSE(fs::exists(dir_ / "out/report.json"));
}
#endif

TEST_F(Cli, GoodRunWritesReportElementsAndImages) {
  const fs::path out = dir_ / "new" / "nested";  // does not exist yet
  std::vector<std::string> args = {(kScenes / "facing-plates.json").string(),
                                   "--report",
                                   (out / "report.json").string(),
                                   "--elements",
                                   (out / "elements.csv").string(),
                                   "--width",
                                   "32",
                                   "--height",
                                   "24"};
#if RADIOSITY_HAVE_IMAGES
  args.insert(args.end(),
              {"--image", (out / "image.png").string(), "--image", (out / "image.exr").string()});
#endif
  const test_run::Run result = run_fast(args);
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_EQ(result.err.find("error:"), std::string::npos) << result.err;

  const nlohmann::json report = nlohmann::json::parse(contents(out / "report.json"));
  for (const char* key : {"method", "backend", "device", "elements", "links", "iterations",
                          "converged", "residual", "timings_s", "skipped", "radiated_power"}) {
    EXPECT_TRUE(report.contains(key)) << key;
  }
  EXPECT_EQ(report.value("method", ""), "jacobi");
  EXPECT_EQ(report.value("backend", ""), "cpu");
  EXPECT_FALSE(report.value("device", "").empty());
  EXPECT_TRUE(report.value("converged", false));
  EXPECT_TRUE(report["timings_s"].is_object());
  EXPECT_GT(report["timings_s"].value("total", 0.0), 0.0);
  EXPECT_TRUE(report["skipped"].is_array());
  EXPECT_GT(report.value("links", 0), 0);

  const std::vector<std::string> rows = lines_of(contents(out / "elements.csv"));
  ASSERT_FALSE(rows.empty());
  EXPECT_EQ(rows[0], "surface,x,y,z,area,r,g,b");
  const size_t elements = report.value("elements", size_t{0});
  EXPECT_EQ(elements, 32u);  // two unit squares in 4 x 4 grids
  ASSERT_EQ(rows.size(), elements + 1);
  double power = 0.0;
  std::vector<int> per_surface(2, 0);
  for (size_t i = 1; i < rows.size(); ++i) {
    const std::vector<std::string> fields = split(rows[i], ',');
    ASSERT_EQ(fields.size(), 8u) << rows[i];
    const int surface = std::stoi(fields[0]);
    ASSERT_TRUE(surface == 0 || surface == 1) << rows[i];
    ++per_surface[surface];
    power +=
        std::stod(fields[4]) * (std::stod(fields[5]) + std::stod(fields[6]) + std::stod(fields[7]));
  }
  EXPECT_EQ(per_surface, std::vector<int>({16, 16}));
  const double reported = report.value("radiated_power", 0.0);
  EXPECT_GT(reported, 0.0);
  EXPECT_NEAR(power, reported, 1e-9 * reported);

#if RADIOSITY_HAVE_IMAGES
  EXPECT_EQ(contents(out / "image.png").substr(0, 4), "\x89PNG");
  EXPECT_EQ(contents(out / "image.exr").substr(0, 4), std::string("\x76\x2f\x31\x01", 4));
#endif
  for (const fs::directory_entry& entry : fs::directory_iterator(out)) {
    EXPECT_EQ(entry.path().filename().string().find(".partial"), std::string::npos)
        << "temporary file left behind: " << entry.path();
  }
}

}  // namespace
}  // namespace radiosity
