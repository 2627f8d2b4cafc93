// suffusion-calibrate end to end: every bad input exits 2 with a one-line message naming the file
// and the column or key, and leaves no card; a small fit writes the card and the report.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

namespace {

/// This process's own folder: ctest runs each test of this file as a process of its own, side by
/// side, and a shared stderr log or input curve would be read while another process rewrites it.
std::string dir() {
  static const std::string folder = [] {
    const std::string path = ::testing::TempDir() + "suffusion_calibrate_cli_" + std::to_string(getpid()) + "/";
    std::filesystem::create_directories(path);
    return path;
  }();
  return folder;
}

std::string read(const std::string& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

/// Runs the tool; returns the exit code and leaves stderr in `error`.
int calibrate(const std::string& arguments, std::string* error = nullptr) {
  const std::string log = dir() + "calibrate_stderr.txt";
  const int status =
      std::system((std::string(SUFFUSION_CALIBRATE_EXECUTABLE) + " " + arguments + " > /dev/null 2> " + log).c_str());
  if (error) *error = read(log);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/// The point driver's drained triaxial of the seed card (2×21 planes) at 100 kPa to 3 %.
const std::string& driver_curve() {
  static const std::string path = [] {
    const std::string card = dir() + "calibrate_cli_card.json";
    nlohmann::json json = nlohmann::json::parse(read(SUFFUSION_SOURCE_DIR "/material/cards/seed_table2.json"));
    json["planes"] = "bazant-oh-21";
    std::ofstream(card) << json.dump();
    const std::string csv = dir() + "calibrate_cli_triaxial.csv";
    const std::string command = std::string(SUFFUSION_POINT_EXECUTABLE) + " --card " + card +
                                " --test drained-triaxial --axial-strain 0.03 --steps 60 --out " + csv + " > /dev/null";
    EXPECT_EQ(std::system(command.c_str()), 0);
    return csv;
  }();
  return path;
}

std::string write(const std::string& name, const std::string& text) {
  const std::string path = dir() + name;
  std::ofstream(path) << text;
  return path;
}

/// A bad input: exit 2, one line naming every `named` string, no card.
void expect_rejected(const std::string& arguments, const std::vector<std::string>& named) {
  const std::string card = dir() + "calibrate_rejected_card.json";
  std::filesystem::remove(card);
  std::string error;
  EXPECT_EQ(calibrate(arguments + " --out " + card, &error), 2) << arguments;
  EXPECT_EQ(std::count(error.begin(), error.end(), '\n'), 1) << error;
  for (const std::string& name : named) EXPECT_NE(error.find(name), std::string::npos) << error << " lacks " << name;
  EXPECT_FALSE(std::filesystem::exists(card)) << arguments;
  EXPECT_FALSE(std::filesystem::exists(card + ".partial")) << arguments;
}

}  // namespace

TEST(CalibrateCommandLine, HelpAndVersion) {
  EXPECT_EQ(calibrate("--help"), 0);
  EXPECT_EQ(calibrate("--version"), 0);
  EXPECT_EQ(calibrate(""), 2);  // --triaxial and --out are required
}

TEST(CalibrateCommandLine, BadInputExitsTwoNamingFileAndColumnOrKey) {
  const std::string good = driver_curve();
  const std::string missing_column = write("calibrate_missing.csv", "eps_axial,p,q\n0,1e5,0\n0.01,1.2e5,6e4\n");
  expect_rejected("--triaxial " + missing_column, {"calibrate_missing.csv", "'eps_vol'"});
  const std::string empty = write("calibrate_empty.csv", "eps_axial,eps_vol,p,q\n");
  expect_rejected("--triaxial " + empty, {"calibrate_empty.csv", "'eps_axial'", "empty"});
  const std::string one_row = write("calibrate_one_row.csv", "eps_axial,eps_vol,p,q\n0,0,1e5,0\n");
  expect_rejected("--triaxial " + one_row, {"calibrate_one_row.csv", "'eps_axial'"});
  const std::string backwards = write("calibrate_backwards.csv",
                                      "eps_axial,eps_vol,p,q\n0,0,1e5,0\n0.02,0.001,1.3e5,9e4\n0.01,0.001,1.2e5,6e4\n");
  expect_rejected("--triaxial " + backwards, {"calibrate_backwards.csv", "'eps_axial'", "monotonic"});
  const std::string not_number =
      write("calibrate_not_number.csv", "eps_axial,eps_vol,p,q\n0,0,1e5,0\n0.01,abc,1.2e5,6e4\n");
  expect_rejected("--triaxial " + not_number, {"calibrate_not_number.csv", "'eps_vol'", "line 3"});
  expect_rejected("--triaxial " + dir() + "calibrate_no_such_file.csv", {"calibrate_no_such_file.csv"});
  expect_rejected("--triaxial " + good + " --fit e_ref,frobnication", {"--fit", "'frobnication'"});
  expect_rejected("--triaxial " + good + " --fit e_ref,e_ref", {"--fit", "'e_ref'"});
  expect_rejected("--triaxial " + good + " --fix frobnication=3", {"--fix", "'frobnication'"});
  expect_rejected("--triaxial " + good + " --fix m", {"--fix", "'m'"});
  expect_rejected("--triaxial " + good + " --fix m=-1", {"'m'", "out of range"});
  expect_rejected("--triaxial " + good + " --fit e_ref,m --fix m=2", {"--fix", "'m'"});
  expect_rejected("--triaxial " + good + " --bound e_ref=0.9:1.0", {"'e_ref'", "exclude the start"});
  expect_rejected("--triaxial " + good + " --bound e_ref=1.0:0.9", {"--bound", "e_ref"});
  expect_rejected("--triaxial " + good + " --bound kt_over_kn=0.1:1", {"--bound", "'kt_over_kn'"});
  expect_rejected("--triaxial " + good + " --fit e_ref --tie phi_0_deg=m", {"--tie", "'m'"});
  expect_rejected("--triaxial " + good + " --e0 0.6,0.7", {"--e0"});
  expect_rejected("--triaxial " + good + " --start " + dir() + "calibrate_no_such_card.json",
                  {"calibrate_no_such_card.json"});
  const std::string bad_card = write("calibrate_bad_card.json", R"({"model": "chang-hicher", "e0": 0.6})");
  expect_rejected("--triaxial " + good + " --start " + bad_card, {"calibrate_bad_card.json"});
  nlohmann::json failing = nlohmann::json::parse(read(SUFFUSION_SOURCE_DIR "/material/cards/seed_table2.json"));
  failing["e_ref"] = 0.2;  // e_c far below e: no interlocking left, the law holds no deviator
  failing["m"] = 15;
  const std::string failing_card = write("calibrate_failing_card.json", failing.dump());
  expect_rejected("--triaxial " + good + " --start " + failing_card, {"calibrate_cli_triaxial.csv", "--start"});
  std::string error;
  EXPECT_EQ(calibrate("--triaxial " + good + " --out /no/such/dir/card.json", &error), 2);
  EXPECT_NE(error.find("/no/such/dir"), std::string::npos) << error;
}

TEST(CalibrateCommandLine, WritesTheCardAndTheReport) {
  const std::string card = dir() + "calibrate_fitted_card.json";
  const std::string report = dir() + "calibrate_report";
  std::filesystem::remove(card);
  nlohmann::json start = nlohmann::json::parse(read(SUFFUSION_SOURCE_DIR "/material/cards/seed_table2.json"));
  start["e_ref"] = 0.8;
  const std::string start_card = write("calibrate_start_card.json", start.dump());
  std::string error;
  ASSERT_EQ(calibrate("--triaxial " + driver_curve() + " --start " + start_card + " --fix planes=bazant-oh-21 --fit "
                      "e_ref --bound e_ref=0.5:1.2 --points 10 --step-strain 5e-4 --out " + card + " --report " +
                      report + " --no-figure",
                      &error),
            0)
      << error;
  // The fitted card is a card: the tool reads it back as a start.
  const nlohmann::json fitted = nlohmann::json::parse(read(card));
  EXPECT_EQ(fitted["model"], "chang-hicher");
  EXPECT_NEAR(fitted["e_ref"].get<double>(), 0.78, 1e-3);
  const nlohmann::json json = nlohmann::json::parse(read(report + "/report.json"));
  for (const char* key : {"fitted", "correlation", "tests", "cost", "initial_cost", "wall_seconds", "warnings", "card",
                          "weights", "command"})
    EXPECT_TRUE(json.contains(key)) << key;
  EXPECT_TRUE(json["fitted"]["e_ref"]["standard_error"].is_number());
  EXPECT_EQ(json["tests"][0]["e0_source"], "column 'e', first row");
  EXPECT_NEAR(json["tests"][0]["confining"].get<double>(), 1e5, 1e-3);
  EXPECT_NE(read(report + "/curves.csv").find("eta_fit"), std::string::npos);
  EXPECT_EQ(calibrate("--triaxial " + driver_curve() + " --start " + card + " --fit e_ref --points 10 --out " + dir() +
                      "calibrate_refit.json --no-figure"),
            0);
}

TEST(CalibrateCommandLine, BadTargetFilesExitTwoNamingFileAndKey) {
  const auto targets = [](const std::string& name, const std::string& text) {
    return "--targets " + write(name, text);
  };
  expect_rejected("--targets " + dir() + "calibrate_no_such_targets.json", {"calibrate_no_such_targets.json"});
  expect_rejected(targets("calibrate_targets_not_json.json", "{\"targets\": "), {"calibrate_targets_not_json.json", "JSON"});
  expect_rejected(targets("calibrate_targets_array.json", "[1, 2]"), {"calibrate_targets_array.json", "object"});
  expect_rejected(targets("calibrate_targets_none.json", R"({"p0": 1e5})"), {"calibrate_targets_none.json", "'targets'"});
  expect_rejected(targets("calibrate_targets_empty.json", R"({"targets": {}})"),
                  {"calibrate_targets_empty.json", "'targets'"});
  expect_rejected(targets("calibrate_targets_unknown_key.json", R"({"pressure": 1e5, "targets": {"peak_contraction": 0.004}})"),
                  {"calibrate_targets_unknown_key.json", "'pressure'"});
  expect_rejected(targets("calibrate_targets_unknown_target.json", R"({"targets": {"friction": 24}})"),
                  {"calibrate_targets_unknown_target.json", "'targets.friction'"});
  expect_rejected(targets("calibrate_targets_text.json", R"({"targets": {"peak_contraction": "0.4 %"}})"),
                  {"calibrate_targets_text.json", "'targets.peak_contraction'"});
  expect_rejected(targets("calibrate_targets_scale.json", R"({"targets": {"peak_contraction": {"value": 0.004, "scale": 0}}})"),
                  {"calibrate_targets_scale.json", "'targets.peak_contraction.scale'"});
  expect_rejected(targets("calibrate_targets_no_value.json", R"({"targets": {"peak_contraction": {"scale": 0.001}}})"),
                  {"calibrate_targets_no_value.json", "'targets.peak_contraction.value'"});
  expect_rejected(targets("calibrate_targets_field.json", R"({"targets": {"peak_contraction": {"value": 0.004, "weight": 1}}})"),
                  {"calibrate_targets_field.json", "'targets.peak_contraction.weight'"});
  expect_rejected(targets("calibrate_targets_p0.json", R"({"p0": -1, "targets": {"peak_contraction": 0.004}})"),
                  {"calibrate_targets_p0.json", "'p0'"});
  expect_rejected(targets("calibrate_targets_pressures.json",
                          R"({"envelope_pressures": [1e5, 1e5], "targets": {"envelope_friction_deg": 24}})"),
                  {"calibrate_targets_pressures.json", "'envelope_pressures'"});
  expect_rejected(targets("calibrate_targets_ratios.json",
                          R"({"degraded_stress_ratios": [0, -0.5], "targets": {"degraded_friction_deg": 19}})"),
                  {"calibrate_targets_ratios.json", "'degraded_stress_ratios[1]'"});
  expect_rejected(targets("calibrate_targets_fe.json", R"({"fe_max": 1.5, "targets": {"degraded_friction_deg": 19}})"),
                  {"calibrate_targets_fe.json", "'fe_max'"});
  const std::string good = write("calibrate_targets_good.json", R"({"targets": {"peak_contraction": 0.004}})");
  expect_rejected("--targets " + good + " --fit frobnication", {"--fit", "'frobnication'"});
  expect_rejected("--targets " + good + " --bound kp_over_kn=2:3", {"'kp_over_kn'", "exclude the start"});
  expect_rejected("--targets " + good + " --triaxial " + driver_curve(), {"--targets"});
  expect_rejected("--targets " + good + " --points 10", {"--points"});
}

TEST(CalibrateCommandLine, WritesTheCardAndTheTargetReport) {
  const std::string card = dir() + "calibrate_targets_card.json";
  const std::string report = dir() + "calibrate_targets_report";
  std::filesystem::remove(card);
  const std::string targets = write("calibrate_targets_contraction.json", R"({"targets": {"peak_contraction": 0.002}})");
  std::string error;
  ASSERT_EQ(calibrate("--targets " + targets + " --fix planes=bazant-oh-21 --fit contact_density --out " + card +
                      " --report " + report, &error),
            0)
      << error;
  const nlohmann::json fitted = nlohmann::json::parse(read(card));
  EXPECT_EQ(fitted["model"], "chang-hicher");
  // The seed card contracts by 0.06 % at N l^3/V = 3.14; its contraction is nearly elastic, so
  // about 1/(N l^3/V): 0.2 % needs about a third of it.
  EXPECT_LT(fitted["contact_density"].get<double>(), 1.5);
  const nlohmann::json json = nlohmann::json::parse(read(report + "/report.json"));
  for (const char* key : {"fitted", "correlation", "targets", "cost", "wall_seconds", "warnings", "card", "command",
                          "conditions"})
    EXPECT_TRUE(json.contains(key)) << key;
  ASSERT_EQ(json["targets"].size(), 1u);
  EXPECT_NEAR(json["targets"][0]["fitted_value"].get<double>(), 0.002, 2e-5);
  EXPECT_EQ(json["residual_variance"], nullptr);  // one target, one key: no spare residual
  EXPECT_NE(json["warnings"].dump().find("as many keys as residuals"), std::string::npos);
}
