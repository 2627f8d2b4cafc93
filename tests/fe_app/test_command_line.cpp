// suffusion-fe as a user meets it: help, version, parameters, bad scenes (exit 2, the file and the
// entry named, no summary.json), and the same factor of safety on 1 and 2 MPI ranks.

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include <unistd.h>

namespace
{
const std::string executable = SUFFUSION_BINARY_DIR "/bin/suffusion-fe";

struct CommandResult
{
  int status;
  std::string output;
};

/// Runs a command with both streams captured; `prefix` may be an mpirun invocation.
CommandResult run(const std::string &arguments, const std::string &prefix = "")
{
  // ctest runs the tests of this file as parallel processes: one log per process.
  const std::string log = testing::TempDir() + "suffusion_fe_log_" + std::to_string(getpid()) + ".txt";
  const int status = std::system((prefix + executable + " " + arguments + " > " + log + " 2>&1").c_str());
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  return {WEXITSTATUS(status), text.str()};
}

std::string fresh_folder(const std::string &name)
{
  const std::string folder = testing::TempDir() + "suffusion_fe_cli_" + name;
  std::filesystem::remove_all(folder);
  std::filesystem::create_directories(folder);
  return folder;
}

/// A copy of the coarse Griffiths–Lane scene with one line replaced (or added at the end).
std::string scene_with(const std::string &folder, const std::string &from, const std::string &to)
{
  std::ifstream in(SUFFUSION_TEST_SCENES "/griffiths_lane_coarse.prm");
  std::stringstream text;
  text << in.rdbuf();
  std::string scene = text.str();
  if (from.empty())
    scene += to + "\n";
  else
  {
    const auto at = scene.find(from);
    if (at == std::string::npos)
      throw std::runtime_error("no '" + from + "' in the scene");
    scene.replace(at, from.size(), to);
  }
  const std::string path = folder + "/scene.prm";
  std::ofstream(path) << scene;
  return path;
}
}  // namespace

TEST(CommandLine, HelpVersionAndParameters)
{
  const CommandResult help = run("--help");
  EXPECT_EQ(help.status, 0);
  EXPECT_NE(help.output.find("--output"), std::string::npos);
  const CommandResult version = run("--version");
  EXPECT_EQ(version.status, 0);
  EXPECT_NE(version.output.find("suffusion-fe"), std::string::npos);
  const CommandResult parameters = run("--print-parameters");
  EXPECT_EQ(parameters.status, 0);
  for (const char *entry : {"Mesh file", "Cards", "Unit weights", "Residual tolerance", "Runaway ratio"})
    EXPECT_NE(parameters.output.find(entry), std::string::npos) << entry;
  EXPECT_EQ(run("").status, 2);
  EXPECT_EQ(run("--no-such-option").status, 2);
}

TEST(CommandLine, BadScenesExitTwoNamingTheFileAndTheEntryAndWriteNoSummary)
{
  struct Case
  {
    std::string name, from, to, expected;
  };
  const std::vector<Case> cases = {
    {"unknown_entry", "", "set No such entry = 1", "No such entry"},
    {"missing_mesh", "meshes/griffiths_lane_ex1_h1.5.msh", "meshes/none.msh", "Mesh file"},
    {"not_a_mesh", "meshes/griffiths_lane_ex1_h1.5.msh", "material/cards/griffiths_lane_ex1.json", "Mesh file"},
    {"missing_card", "material/cards/griffiths_lane_ex1.json", "material/cards/none.json", "Cards"},
    {"card_fails_checks", "material/cards/griffiths_lane_ex1.json", "fe_app/scenes/k0_column.prm", "Cards"},
    {"material_without_card", "1: material/cards/griffiths_lane_ex1.json", "7: material/cards/griffiths_lane_ex1.json",
     "Unit weights"},
    {"id_without_card", "set Unit weights = 1: 20e3",
     "set Unit weights = 1: 20e3, 7: 20e3", "Unit weights"},
    {"bad_number", "set Increments = 2", "set Increments = two", "Increments"},
    {"bad_monitor", "set Monitor point = 12, 10", "set Monitor point = 12", "Monitor point"},
    {"unparsable_expression", "", "subsection Erosion\n set Enabled = true\n set Eroded fraction = 0.1 * (t\nend",
     "Eroded fraction"},
    {"fe_out_of_range", "", "subsection Erosion\n set Enabled = true\n set Eroded fraction = 2 * t\nend",
     "Eroded fraction"},
    {"zone_fe_out_of_range", "", "subsection Erosion\n set Enabled = true\n set Zone polygon = 0, 0; 1, 0; 1, 1\n"
     " set Zone history = 0, 0; 1, 1.5\nend", "Zone history"},
    {"extrusion_in_2d", "", "subsection Geometry\n set Extrusion length = 10\nend", "Extrusion length"},
  };
  for (const Case &c : cases)
  {
    const std::string folder = fresh_folder(c.name);
    const std::string scene = scene_with(folder, c.from, c.to);
    const CommandResult result = run(scene + " --output " + folder + "/out");
    EXPECT_EQ(result.status, 2) << c.name << ": " << result.output;
    EXPECT_NE(result.output.find("scene.prm"), std::string::npos) << c.name << ": " << result.output;
    EXPECT_NE(result.output.find(c.expected), std::string::npos) << c.name << ": " << result.output;
    EXPECT_FALSE(std::filesystem::exists(folder + "/out/summary.json")) << c.name;
    EXPECT_EQ(std::count(result.output.begin(), result.output.end(), '\n'), 1) << c.name << ": one line\n"
                                                                                << result.output;
  }
}

TEST(CommandLine, EveryShippedSceneChecks)
{
  // fe_app/scenes as a user gets them: every scene, its cards and its mesh file found and valid
  // (a renamed mesh or card, or a material id without a card, exits 2).
  const std::filesystem::path shipped = std::filesystem::path(SUFFUSION_TEST_SCENES) / ".." / ".." / ".." / "fe_app" / "scenes";
  std::string arguments = "--check";
  unsigned int scenes = 0;
  for (const auto &entry : std::filesystem::directory_iterator(shipped))
    if (entry.path().extension() == ".prm")
    {
      arguments += " " + entry.path().string();
      ++scenes;
    }
  ASSERT_GE(scenes, 9u);
  const CommandResult result = run(arguments);
  EXPECT_EQ(result.status, 0) << result.output;
  std::size_t valid = 0;
  for (std::size_t at = result.output.find(": valid"); at != std::string::npos; at = result.output.find(": valid", at + 1))
    ++valid;
  EXPECT_EQ(valid, scenes) << result.output;
}

const std::string mpirun = "OMP_NUM_THREADS=1 mpirun --allow-run-as-root --oversubscribe -np ";

nlohmann::json read_summary(const std::string &path)
{
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

/// Runs a scene on 1 and on 2 MPI ranks into FOLDER/one and FOLDER/two; their summaries.
std::pair<nlohmann::json, nlohmann::json> run_on_one_and_two_ranks(const std::string &scene, const std::string &folder)
{
  for (const std::string ranks : {"1", "2"})
  {
    const CommandResult result = run(scene + " --output " + folder + (ranks == "1" ? "/one" : "/two"), mpirun + ranks + " ");
    EXPECT_EQ(result.status, 0) << result.output;
  }
  return {read_summary(folder + "/one/summary.json"), read_summary(folder + "/two/summary.json")};
}

TEST(CommandLine, OneAndTwoRanksGiveTheSameFactorOfSafety)
{
  const std::string folder = fresh_folder("ranks");
  const auto [a, b] = run_on_one_and_two_ranks(SUFFUSION_TEST_SCENES "/griffiths_lane_coarse.prm", folder);
  EXPECT_EQ(b["ranks"], 2);
  EXPECT_NEAR(a["fos_initial"].get<double>(), b["fos_initial"].get<double>(), 0.005);
  EXPECT_TRUE(std::filesystem::exists(folder + "/two/solution-0000.0001.vtu"));
}

TEST(CommandLine, OneAndTwoRanksGiveTheSameFactorOfSafetyOfTheRockToeDike)
{
  // The Chang–Hicher fill's rebuilt trials, on the coarse dike with a rock toe (no wedge of fill
  // at the toe): within 0.01 on 1 and 2 ranks, its bisection's brackets 0.008 wide. Measured:
  // 1.7930 [1.7891, 1.7969] on both, in 42 and 33 s (the default coarse dike with the same card
  // and controls: 1.8789 on both).
  const std::string folder = fresh_folder("rock_toe_ranks");
  const auto [a, b] = run_on_one_and_two_ranks(SUFFUSION_TEST_SCENES "/rock_toe_coarse.prm", folder);
  ASSERT_TRUE(a.contains("fos_initial") && b.contains("fos_initial")) << a.dump(2) << b.dump(2);
  EXPECT_EQ(b["ranks"], 2);
  EXPECT_GE(a["fos_initial"].get<double>(), 1.2);
  EXPECT_LE(a["fos_initial"].get<double>(), 2.0);
  EXPECT_NEAR(a["fos_initial"].get<double>(), b["fos_initial"].get<double>(), 0.01);
}

TEST(CommandLine, TwoRanksShareTheLawsWorkNotTheCells)
{
  // The default dike under gravity: 208 Chang–Hicher fill cells (9 points, each weighing 1 + 12)
  // and 244 elastic foundation cells (9 points weighing 1).
  const std::string folder = fresh_folder("partition");
  const CommandResult result =
    run(SUFFUSION_TEST_SCENES "/dike_gravity.prm --output " + folder, mpirun + "2 ");
  ASSERT_EQ(result.status, 0) << result.output;
  const nlohmann::json summary = read_summary(folder + "/summary.json");
  const std::vector<double> weights = summary["partition"]["weight_per_rank"],
                            cells = summary["partition"]["cells_per_rank"];
  ASSERT_EQ(weights.size(), 2u);
  EXPECT_EQ(cells[0] + cells[1], 452);
  EXPECT_EQ(weights[0] + weights[1], 208 * 9 * 13 + 244 * 9);
  EXPECT_LT(std::max(weights[0], weights[1]) / std::min(weights[0], weights[1]), 1.05);
}

TEST(CommandLine, OneAndTwoRanksStopTheErosionAtTheSameErodedFraction)
{
  const std::string folder = fresh_folder("erosion_ranks");
  const auto [a, b] = run_on_one_and_two_ranks(SUFFUSION_TEST_SCENES "/dike_toe_coarse.prm", folder);
  EXPECT_EQ(b["ranks"], 2);
  EXPECT_NEAR(a["erosion"]["fe_max_reached"].get<double>(), b["erosion"]["fe_max_reached"].get<double>(), 0.005);
  const double settlement = a["erosion"]["monitor_displacement"][1].get<double>();
  EXPECT_NEAR(b["erosion"]["monitor_displacement"][1].get<double>(), settlement, 1e-3 * std::abs(settlement));
}
