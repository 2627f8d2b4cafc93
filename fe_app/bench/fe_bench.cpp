// suffusion-fe-bench --table NAME [--out-dir DIR] [--repeat N]: speed against error of the FE
// application. Runs the validation scenes with overridden settings (the stability method, mesh,
// element degree, load increments, bisection tolerance, Newton ceiling, linear solver), the coarse dike's erosion
// (contact-plane rule, erosion step, three meshes; 1 against 2 ranks), the default scene and the
// dike with a rock toe with their factors of safety (mesh, erosion step, trial controls), and
// prints one markdown table per study on rank 0: per row the setting, cells, dofs, FoS, its error
// against the reference named in the title, the bracket, the study's own columns, Newton
// iterations, the wall time and its split. Results and commands: fe_app/docs/validation.md.

#include "suffusion/fe/scene.hpp"
#include "suffusion/fe/simulation.hpp"

#include <deal.II/base/mpi.h>
#include <deal.II/base/multithread_info.h>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

using namespace suffusion::fe;
using nlohmann::json;

namespace
{
const std::string repository = SUFFUSION_SOURCE_DIR;
const std::string griffiths_lane_scene = repository + "/tests/fe_app/scenes/griffiths_lane_coarse.prm";
const std::string ssnp006_scene = repository + "/fe_app/bench/ssnp006_coarse.prm";
const std::string infinite_slope_scene = repository + "/fe_app/scenes/infinite_slope.prm";
const std::string k0_column_scene = repository + "/fe_app/scenes/k0_column.prm";
const std::string column_3d_scene = repository + "/fe_app/bench/column_3d.prm";
const std::string dike_toe_scene = repository + "/tests/fe_app/scenes/dike_toe_coarse.prm";

// The references of FE.md. Errors are taken against the limit-equilibrium values where a slope has
// one (a single precise number); the titles also name the FE references.
constexpr double griffiths_lane_bishop = 1.380;
constexpr double ssnp006_bishop = 1.534;
const double infinite_slope_exact = std::tan(30 * M_PI / 180) / std::tan(20 * M_PI / 180);

/// The Griffiths–Lane level of the studies of one setting, and the finest level (the ranks table,
/// and the iteration ceiling again: there Newton stagnates for many iterations before it converges).
constexpr unsigned int study_refinement = 1;
constexpr unsigned int ranks_refinement = 2;

struct Row
{
  std::string setting;
  Scene scene;
};

/// The error of a row: |FoS − reference| for a slope, the stress error for the K0 column.
using ErrorMeasure = std::function<std::optional<double>(const Scene &, const json &summary, MPI_Comm)>;

/// A column of a table beyond the common ones: its header and its cell from a run's summary.
struct Column
{
  std::string header;
  std::function<std::string(const json &summary)> cell;
};

struct Table
{
  std::string key;    ///< folder name of its runs
  std::string title;  ///< names the reference and what the error column is
  std::string setting_header;
  ErrorMeasure error;
  std::vector<Row> rows;
  std::vector<Column> extra_columns = {};  ///< printed after the bracket
};

/// A scene of the studies: read, then changed by `change`. Every run writes its VTU (the output
/// column measures it) but no mechanism picture (a Python process, not the FE code). The studies
/// of one setting measure the bisection on failed trials (their bracket and tolerance columns);
/// the method table sets the method itself.
Scene scene_with(const std::string &file, const std::function<void(Scene &)> &change = {})
{
  Scene scene = Scene::read(file);
  scene.output.write_vtu = true;
  scene.output.mechanism_picture = false;
  scene.limit_point.method = StabilityMethod::failed_trial;
  if (change)
    change(scene);
  return scene;
}

Scene griffiths_lane(unsigned int refinement, const std::function<void(Scene &)> &change = {})
{
  return scene_with(griffiths_lane_scene, [&](Scene &scene) {
    scene.geometry.global_refinement = refinement;
    if (change)
      change(scene);
  });
}

ErrorMeasure factor_of_safety_error(double reference)
{
  return [reference](const Scene &, const json &summary, MPI_Comm) -> std::optional<double> {
    if (summary["fos_initial"].is_null())
      return std::nullopt;
    return std::abs(summary["fos_initial"].get<double>() - reference);
  };
}

/// The K0 column's error: the monitor's (surface) settlement under gravity against the exact
/// γH²/(2M) of a laterally confined elastic column, M = E(1−ν)/((1+ν)(1−2ν)), relative to it. With
/// Q2 the exact displacement (quadratic in depth) is in the finite-element space.
std::optional<double> k0_settlement_error(const Scene &scene, const json &summary, MPI_Comm)
{
  if (!summary.contains("monitor_displacement_gravity"))
    return std::nullopt;
  std::ifstream card_file(scene.materials.cards.at(1));
  const json card = json::parse(card_file);
  const double young = card.at("young").get<double>(), poisson = card.at("poisson").get<double>();
  const double constrained_modulus = young * (1 - poisson) / ((1 + poisson) * (1 - 2 * poisson));
  const double height = scene.geometry.box_size[1];
  const double exact = scene.materials.unit_weight.at(1) * height * height / (2 * constrained_modulus);
  const double settlement = -summary["monitor_displacement_gravity"][1].get<double>();
  return std::abs(settlement - exact) / exact;
}

/// A file-name-safe form of a row's setting.
std::string slug(const std::string &text)
{
  std::string result;
  for (const char c : text)
    result += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  return result;
}

/// The slowest rank's time: the ranks wait for each other at every solve.
double slowest(double seconds, MPI_Comm communicator)
{
  return dealii::Utilities::MPI::max(seconds, communicator);
}

/// std::cout into a file while it lives (the runs' logs go to their folders, not between the tables).
class RedirectedOutput
{
public:
  explicit RedirectedOutput(const std::string &file) : log_(file), console_(std::cout.rdbuf(log_.rdbuf())) {}
  ~RedirectedOutput() { std::cout.rdbuf(console_); }
  RedirectedOutput(const RedirectedOutput &) = delete;
  RedirectedOutput &operator=(const RedirectedOutput &) = delete;

private:
  std::ofstream log_;
  std::streambuf *console_;
};

/// Runs one row `repeats` times and keeps the run of median wall time; its times are the slowest
/// rank's. The run's own log goes to run.log in its folder.
json run_row(const Row &row, const std::string &directory, unsigned int repeats, MPI_Comm communicator)
{
  std::vector<json> runs;
  for (unsigned int repeat = 0; repeat < repeats; ++repeat)
  {
    std::filesystem::create_directories(directory);
    json summary;
    {
      const RedirectedOutput log(directory + "/run.log");
      summary = run_scene(row.scene, directory, communicator);
    }
    summary["wall_seconds"] = slowest(summary["wall_seconds"].get<double>(), communicator);
    for (auto &[part, seconds] : summary["timings"].items())
      seconds = slowest(seconds.get<double>(), communicator);
    runs.push_back(summary);
  }
  std::sort(runs.begin(), runs.end(), [](const json &a, const json &b) {
    return a["wall_seconds"].get<double>() < b["wall_seconds"].get<double>();
  });
  return runs[runs.size() / 2];
}

std::string format(const char *pattern, double value)
{
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, pattern, value);
  return buffer;
}

std::string table_line(const std::vector<std::string> &cells)
{
  std::string line = "|";
  for (const std::string &cell : cells)
    line += " " + cell + " |";
  return line;
}

/// Runs a table's rows and prints it on rank 0, a row as soon as it is measured.
void run_table(const Table &table, const std::string &out_dir, unsigned int repeats, MPI_Comm communicator)
{
  const bool root = dealii::Utilities::MPI::this_mpi_process(communicator) == 0;
  std::vector<std::string> header = {table.setting_header, "cells", "dofs", "FoS", "error", "bracket"};
  for (const Column &column : table.extra_columns)
    header.push_back(column.header);
  header.insert(header.end(), {"Newton its", "wall [s]", "material [s]", "assembly [s]", "linear solve [s]",
                               "output [s]"});
  if (root)
  {
    std::cout << "\n### " << table.title << "\n\n" << table_line(header) << "\n|";
    for (std::size_t column = 0; column < header.size(); ++column)
      std::cout << (column == 0 ? "---|" : "--:|");
    std::cout << std::endl;
  }
  for (std::size_t index = 0; index < table.rows.size(); ++index)
  {
    const Row &row = table.rows[index];
    const std::string directory = out_dir + "/" + table.key + "/" + std::to_string(index) + "_" + slug(row.setting);
    std::vector<std::string> cells = {row.setting};
    try
    {
      const json summary = run_row(row, directory, repeats, communicator);
      const std::optional<double> error = table.error(row.scene, summary, communicator);
      const json &fos = summary["fos_initial"];
      std::string bracket = "—";
      if (summary.contains("fos_bracket"))
      {
        const json &upper = summary["fos_bracket"][1];
        bracket = "[" + format("%.4f", summary["fos_bracket"][0].get<double>()) + ", " +
                  (upper.is_null() ? std::string("none") : format("%.4f", upper.get<double>())) + "]";
      }
      const json &timings = summary["timings"];
      cells.insert(cells.end(),
                   {std::to_string(summary["cells"].get<unsigned long>()),
                    std::to_string(summary["dofs"].get<unsigned long>()),
                    fos.is_null() ? (summary["failed"].get<bool>() ? "failed" : "—") : format("%.4f", fos.get<double>()),
                    error ? format(fos.is_null() ? "%.1e" : "%.4f", *error) : "—", bracket});
      for (const Column &column : table.extra_columns)
        cells.push_back(column.cell(summary));
      cells.insert(cells.end(),
                   {std::to_string(summary["newton_iterations_total"].get<unsigned int>()),
                    format("%.3g", summary["wall_seconds"].get<double>()),
                    format("%.3g", timings["material_updates"].get<double>()),
                    format("%.3g", timings["assembly"].get<double>()),
                    format("%.3g", timings["linear_solve"].get<double>()),
                    format("%.3g", timings["output"].get<double>())});
    }
    catch (const std::exception &error)
    {
      // A row that throws (a solver that breaks down) is a result: say so and go on.
      std::string message = error.what();
      message = message.substr(0, message.find('\n'));
      cells.push_back("error: " + message.substr(0, 120));
    }
    if (root)
      std::cout << table_line(cells) << std::endl;
  }
}

std::vector<Table> validation_tables()
{
  Table griffiths_lane_table{"validation_griffiths_lane",
                             "Griffiths & Lane ex. 1 (coarse mesh h = 1.5, Q2): error against Bishop–Morgenstern 1.380 "
                             "(their FE: 1.4)",
                             "global refinement", factor_of_safety_error(griffiths_lane_bishop), {}};
  Table ssnp006_table{"validation_ssnp006",
                      "SSNP006 (coarse mesh h = 1, Q2): error against Bishop 1.534 (PLAXIS strength reduction: 1.54)",
                      "global refinement", factor_of_safety_error(ssnp006_bishop), {}};
  for (unsigned int refinement = 0; refinement <= 2; ++refinement)
  {
    griffiths_lane_table.rows.push_back({std::to_string(refinement), griffiths_lane(refinement)});
    ssnp006_table.rows.push_back({std::to_string(refinement), scene_with(ssnp006_scene, [&](Scene &scene) {
                                    scene.geometry.global_refinement = refinement;
                                  })});
  }
  Table infinite_slope_table{"validation_infinite_slope",
                             "Dry infinite slope, β = 20°, φ' = ψ = 30° (Q2): error against tan 30°/tan 20° = " +
                               format("%.4f", infinite_slope_exact),
                             "box cells", factor_of_safety_error(infinite_slope_exact), {}};
  Table k0_table{"validation_k0_column",
                 "K0 column, elastic (Q2): error = |surface settlement − γH²/(2M)| / (γH²/(2M)), "
                 "M = E(1−ν)/((1+ν)(1−2ν)) (exact: 0)",
                 "box cells", k0_settlement_error, {}};
  for (const unsigned int cells : {5u, 10u, 20u})
  {
    const auto column_cells = [cells](Scene &scene) { scene.geometry.box_cells = {1, cells}; };
    const std::string setting = "1 × " + std::to_string(cells);
    infinite_slope_table.rows.push_back({setting, scene_with(infinite_slope_scene, column_cells)});
    k0_table.rows.push_back({setting, scene_with(k0_column_scene, column_cells)});
  }
  return {griffiths_lane_table, ssnp006_table, infinite_slope_table, k0_table};
}

/// The validation slopes by both methods: the limit of λ along the work-controlled path against
/// the bisection on failed trials, with the path's verdict and its number of steps.
Table method_table()
{
  Table table{"method",
              "Validation slopes, limit point of the continuation against bisection on failed trials (Q2): "
              "error against Bishop–Morgenstern 1.380 (Griffiths & Lane), Bishop 1.534 (SSNP006), "
              "tan 30°/tan 20° (infinite slope)",
              "slope, method",
              [](const Scene &scene, const json &summary, MPI_Comm) -> std::optional<double> {
                if (summary["fos_initial"].is_null())
                  return std::nullopt;
                const double reference = scene.file == infinite_slope_scene ? infinite_slope_exact
                                         : scene.file == ssnp006_scene     ? ssnp006_bishop
                                                                           : griffiths_lane_bishop;
                return std::abs(summary["fos_initial"].get<double>() - reference);
              },
              {},
              {{"limit", [](const json &summary) {
                  const json &entry = summary["fos_at"][0];
                  return entry.contains("limit") ? entry["limit"].get<std::string>() : std::string("bracket");
                }},
               {"steps or trials", [](const json &summary) {
                  const json &entry = summary["fos_at"][0];
                  return std::to_string(entry.contains("path") ? entry["path"].size() - 1 : entry["trials"].size());
                }}}};
  const std::vector<std::pair<std::string, std::function<Scene()>>> slopes = {
    {"Griffiths & Lane h1.5 ref 0", [] { return griffiths_lane(0); }},
    {"Griffiths & Lane h1.5 ref 1", [] { return griffiths_lane(1); }},
    {"Griffiths & Lane h1.5 ref 2", [] { return griffiths_lane(2); }},
    {"SSNP006 h1 ref 0", [] { return scene_with(ssnp006_scene); }},
    {"SSNP006 h1 ref 1", [] { return scene_with(ssnp006_scene, [](Scene &scene) { scene.geometry.global_refinement = 1; }); }},
    {"infinite slope 1 × 10", [] { return scene_with(infinite_slope_scene); }}};
  for (const auto &[name, make] : slopes)
    for (const StabilityMethod method : {StabilityMethod::failed_trial, StabilityMethod::continuation})
    {
      Scene scene = make();
      scene.limit_point.method = method;
      table.rows.push_back({name + (method == StabilityMethod::continuation ? ", limit point" : ", bisection"), scene});
    }
  return table;
}

/// The continuation's controls on Griffiths–Lane (h1.5, ref 1): each halved or doubled against
/// the defaults, the FoS must not move by more than its tolerance for the answer to be the slope's.
Table path_controls_table()
{
  Table table{"path_controls",
              "Griffiths & Lane ex. 1 (h1.5, ref 1, Q2), limit point against the path's controls: error against "
              "Bishop–Morgenstern 1.380",
              "control", factor_of_safety_error(griffiths_lane_bishop), {},
              {{"limit", [](const json &summary) { return summary["fos_at"][0]["limit"].get<std::string>(); }},
               {"steps", [](const json &summary) { return std::to_string(summary["fos_at"][0]["path"].size() - 1); }}}};
  const std::vector<std::pair<std::string, std::function<void(LimitPointParameters &)>>> controls = {
    {"defaults", [](LimitPointParameters &) {}},
    {"Factor tolerance 5e-4", [](LimitPointParameters &p) { p.factor_tolerance = 5e-4; }},
    {"Flat slope 1e-4", [](LimitPointParameters &p) { p.flat_slope = 1e-4; }},
    {"First step 0.025", [](LimitPointParameters &p) { p.first_step = 0.025; }},
    {"Bend 0.25", [](LimitPointParameters &p) { p.bend = 0.25; }},
    {"Perturbation 1e-7", [](LimitPointParameters &p) { p.perturbation = 1e-7; }}};
  for (const auto &[name, change] : controls)
    table.rows.push_back({name, griffiths_lane(study_refinement, [&](Scene &scene) {
                            scene.limit_point.method = StabilityMethod::continuation;
                            change(scene.limit_point);
                          })});
  table.rows.push_back({"Residual tolerance 1e-9", griffiths_lane(study_refinement, [](Scene &scene) {
                          scene.limit_point.method = StabilityMethod::continuation;
                          scene.solver.residual_tolerance = 1e-9;
                        })});
  return table;
}

/// Griffiths–Lane at mesh size h: the coarse mesh (h = 1.5) and the shipped one (h = 0.75),
/// refined globally (each refinement halves h).
Table mesh_table()
{
  Table table{"mesh", "Griffiths & Lane ex. 1, FoS against mesh size (Q2): error against Bishop–Morgenstern 1.380",
              "mesh, refinement", factor_of_safety_error(griffiths_lane_bishop), {}};
  for (unsigned int refinement = 0; refinement <= 2; ++refinement)
    table.rows.push_back({"h = " + format("%g", 1.5 / (1 << refinement)) + " (h1.5 mesh, ref " +
                            std::to_string(refinement) + ")",
                          griffiths_lane(refinement)});
  const std::string shipped = repository + "/fe_app/scenes/griffiths_lane_ex1.prm";
  for (unsigned int refinement = 0; refinement <= 1; ++refinement)
    table.rows.push_back({"h = " + format("%g", 0.75 / (1 << refinement)) + " (h0.75 mesh, ref " +
                            std::to_string(refinement) + ")",
                          scene_with(shipped, [&](Scene &scene) { scene.geometry.global_refinement = refinement; })});
  return table;
}

Table degree_table()
{
  Table table{"degree",
              "Griffiths & Lane ex. 1, element degree on the same meshes: error against Bishop–Morgenstern 1.380",
              "element, refinement", factor_of_safety_error(griffiths_lane_bishop), {}};
  for (unsigned int refinement = 0; refinement <= 1; ++refinement)
    for (unsigned int degree = 1; degree <= 3; ++degree)
      table.rows.push_back({"Q" + std::to_string(degree) + ", ref " + std::to_string(refinement),
                            griffiths_lane(refinement, [degree](Scene &scene) { scene.element_degree = degree; })});
  return table;
}

/// One setting of the Griffiths–Lane slope varied over `values`, at each of `refinements`.
template <typename Value>
Table griffiths_lane_study(const std::string &key, const std::string &what, const std::vector<Value> &values,
                           const std::vector<unsigned int> &refinements,
                           const std::function<void(Scene &, Value)> &set)
{
  std::string levels;
  for (const unsigned int refinement : refinements)
    levels += (levels.empty() ? "" : ", ") + std::to_string(refinement);
  Table table{key,
              "Griffiths & Lane ex. 1 (h1.5 mesh, ref " + levels + ", Q2), " + what +
                ": error against Bishop–Morgenstern 1.380",
              what + (refinements.size() > 1 ? ", refinement" : ""), factor_of_safety_error(griffiths_lane_bishop), {}};
  for (const unsigned int refinement : refinements)
    for (const Value value : values)
    {
      std::ostringstream setting;
      setting << value;
      if (refinements.size() > 1)
        setting << ", ref " << refinement;
      table.rows.push_back({setting.str(), griffiths_lane(refinement, [&](Scene &scene) { set(scene, value); })});
    }
  return table;
}

Table solver_table()
{
  Table table{"solver",
              "Linear solver: MUMPS (direct) against GMRES + ML AMG (rigid-body modes); Q2; error against Bishop–"
              "Morgenstern 1.380 for the slope, none for the 3D column (gravity only)",
              "problem, solver", factor_of_safety_error(griffiths_lane_bishop), {}};
  for (unsigned int refinement = 1; refinement <= 2; ++refinement)
    for (const LinearSolver solver : {LinearSolver::direct, LinearSolver::gmres_amg})
      table.rows.push_back({"GL 2D ref " + std::to_string(refinement) + ", " + to_string(solver),
                            griffiths_lane(refinement, [&](Scene &scene) { scene.solver.linear_solver = solver; })});
  for (const unsigned int scale : {1u, 2u})
    for (const LinearSolver solver : {LinearSolver::direct, LinearSolver::gmres_amg})
    {
      const std::vector<unsigned int> cells = {4 * scale, 10 * scale, 4 * scale};
      table.rows.push_back({"3D column " + std::to_string(cells[0]) + "×" + std::to_string(cells[1]) + "×" +
                              std::to_string(cells[2]) + ", " + to_string(solver),
                            scene_with(column_3d_scene, [&](Scene &scene) {
                              scene.geometry.box_cells = cells;
                              scene.solver.linear_solver = solver;
                            })});
    }
  return table;
}

/// The coarse dike with the suffusion zone at its toe, erosion only (no strength reduction: the
/// rebuilt trials would dominate every row): how far erosion gets (fe) and the crest settlement
/// there against the contact-plane rule, the erosion step and the mesh. No reference: the rows
/// are read against each other.
std::vector<Column> erosion_columns()
{
  return {{"fe reached", [](const json &summary) { return format("%.4f", summary["erosion"]["fe_max_reached"].get<double>()); }},
          {"crest settlement [mm]", [](const json &summary) {
             // No accepted erosion step, no displacement to report.
             const json &erosion = summary["erosion"];
             return erosion.contains("monitor_displacement")
                      ? format("%.4f", -1e3 * erosion["monitor_displacement"][1].get<double>())
                      : std::string("—");
           }}};
}

Table erosion_table(const std::string &out_dir, MPI_Comm communicator)
{
  Table table{"erosion",
              "Dike, suffusion zone at the downstream toe, erosion without strength reduction (Q2, MUMPS): where "
              "the erosion stops against the law's contact-plane rule, the erosion step and the mesh",
              "setting", [](const Scene &, const json &, MPI_Comm) { return std::optional<double>(); }, {},
              erosion_columns()};
  std::ifstream card_file(repository + "/material/cards/dike_fill.json");
  const json card = json::parse(card_file);
  std::filesystem::create_directories(out_dir + "/cards");
  for (const std::string rule : {"bazant-oh-21", "bazant-oh-33", "bazant-oh-37"})
  {
    json ruled = card;
    ruled["planes"] = rule;
    const std::string path = out_dir + "/cards/dike_fill_" + rule + ".json";
    if (dealii::Utilities::MPI::this_mpi_process(communicator) == 0)
      std::ofstream(path) << ruled.dump() << "\n";
    table.rows.push_back({"h = 2 m, " + rule, scene_with(dike_toe_scene, [&](Scene &scene) {
                            scene.materials.cards[1] = path;
                          })});
  }
  table.rows.push_back({"h = 2 m, erosion steps halved (first 0.025, largest 0.05)",
                        scene_with(dike_toe_scene, [](Scene &scene) {
                          scene.erosion.first_step = 0.025;
                          scene.erosion.maximum_step = 0.05;
                        })});
  table.rows.push_back({"h = 1 m (the shipped mesh), 15 Newton its", scene_with(dike_toe_scene, [](Scene &scene) {
                          scene.geometry.mesh_file = repository + "/meshes/dike.msh";
                        })});
  table.rows.push_back({"h = 1 m, 30 Newton its (the default scene's)", scene_with(dike_toe_scene, [](Scene &scene) {
                          scene.geometry.mesh_file = repository + "/meshes/dike.msh";
                          scene.solver.maximum_iterations = 30;
                        })});
  // The third mesh of the spread: the shipped mesh with every cell split in four.
  table.rows.push_back({"h = 0.5 m (the shipped mesh refined once), 30 Newton its",
                        scene_with(dike_toe_scene, [](Scene &scene) {
                          scene.geometry.mesh_file = repository + "/meshes/dike.msh";
                          scene.geometry.global_refinement = 1;
                          scene.solver.maximum_iterations = 30;
                        })});
  MPI_Barrier(communicator);  // every rank reads the cards rank 0 wrote
  return table;
}

/// The columns of a scene with strength reduction before erosion, at t = 0.05 and just before the
/// erosion stops (the FoS column: before erosion).
std::vector<Column> erosion_factor_of_safety_columns()
{
  const auto fos_labelled = [](const std::string &label) {
    return [label](const json &summary) {
      for (const json &state : summary["fos_at"])
        if (state["label"] == label)
          return format("%.4f", state["fos"].get<double>());
      return std::string("—");
    };
  };
  return {{"FoS at t = 0.05", fos_labelled("t = 0.0500")},
          {"FoS before the stop", fos_labelled("just before failure")},
          {"fe reached", [](const json &summary) { return format("%.4f", summary["erosion"]["fe_max_reached"].get<double>()); }},
          {"verdict", [](const json &summary) { return std::string(summary["failed"].get<bool>() ? "failure" : "no failure"); }}};
}

/// A table of full runs of an erosion scene with its strength reductions, the first row the scene
/// on its coarse mesh (h = 2 m).
Table erosion_scene_table(const std::string &key, const std::string &title, const std::string &scene_file,
                          const std::string &coarse_mesh)
{
  Table table{key, title, "setting", [](const Scene &, const json &, MPI_Comm) { return std::optional<double>(); }, {},
              erosion_factor_of_safety_columns()};
  table.rows.push_back({"h = 2 m", scene_with(scene_file, [coarse_mesh](Scene &scene) {
                          scene.geometry.mesh_file = repository + "/meshes/" + coarse_mesh;
                        })});
  return table;
}

/// The default scene itself: its factors of safety and where it fails against the mesh, the
/// erosion step and the trials' controls. Each row is a full run of the scene (minutes): run it
/// on its own.
Table default_scene_table()
{
  const std::string default_scene = repository + "/fe_app/scenes/default.prm", coarse_mesh = "dike_h2.msh";
  Table table = erosion_scene_table(
    "erosion_fos",
    "The default scene (dike, suffusion zone at the downstream toe; Q2, MUMPS): factors of safety and the erosion "
    "failure against the mesh and the erosion step (FoS column: before erosion)",
    default_scene, coarse_mesh);
  table.rows.push_back({"h = 2 m, erosion steps halved (first 0.025, largest 0.05)",
                        scene_with(default_scene, [coarse_mesh](Scene &scene) {
                          scene.geometry.mesh_file = repository + "/meshes/" + coarse_mesh;
                          scene.erosion.first_step = 0.025;
                          scene.erosion.maximum_step = 0.05;
                        })});
  const Scene shipped = scene_with(default_scene);
  table.rows.push_back({"h = 1 m (the scene as shipped)", shipped});
  // The same answers at a higher cost: every trial rebuilt from the initial state.
  table.rows.push_back({"h = 1 m, trials not shared between the reductions", scene_with(default_scene, [](Scene &scene) {
                          scene.strength_reduction.reuse_trials = false;
                        })});
  // Half the bisection's bracket: what a tighter FoS costs, and whether 1 and 2 ranks, whose trials
  // near the limit hold or fail on round-off, then agree more closely.
  table.rows.push_back({"h = 1 m, tolerance " + format("%g", shipped.strength_reduction.tolerance / 2),
                        scene_with(default_scene, [](Scene &scene) { scene.strength_reduction.tolerance /= 2; })});
  // What the failing trials cost and what the FoS moves by: Newton giving up on a cycling
  // residual (Solver/Stall iterations, 0: off), and fewer halvings of the rebuilt trials' steps.
  for (const unsigned int stall : {0u, 6u, 10u})
    for (const unsigned int halvings : {3u, 4u})
      if (stall != shipped.solver.stall_iterations || halvings != shipped.strength_reduction.rebuilt_trial_halvings)
        table.rows.push_back({"h = 1 m, stall " + std::to_string(stall) + ", trial halvings " + std::to_string(halvings),
                              scene_with(default_scene, [stall, halvings](Scene &scene) {
                                scene.solver.stall_iterations = stall;
                                scene.strength_reduction.rebuilt_trial_halvings = halvings;
                              })});
  return table;
}

/// The dike with a rock toe (no wedge of fill at the toe): its factors of safety and failure
/// against three meshes, the trials' smallest step and the bisection's bracket, each of which
/// moves the default scene's answers. Run it on 1 and on 2 ranks.
Table rock_toe_table()
{
  const std::string rock_toe_scene = repository + "/fe_app/scenes/rock_toe.prm";
  Table table = erosion_scene_table(
    "rock_toe",
    "The dike with a rock toe (suffusion zone in the fill against it; Q2, MUMPS): factors of safety and the erosion "
    "failure against the mesh and the trials' controls (FoS column: before erosion)",
    rock_toe_scene, "dike_rock_toe_h2.msh");
  const Scene shipped = scene_with(rock_toe_scene);
  table.rows.push_back({"h = 1 m (the scene as shipped)", shipped});
  table.rows.push_back({"h = 1 m, trial halvings " + std::to_string(shipped.strength_reduction.rebuilt_trial_halvings + 2),
                        scene_with(rock_toe_scene, [](Scene &scene) { scene.strength_reduction.rebuilt_trial_halvings += 2; })});
  table.rows.push_back({"h = 1 m, tolerance " + format("%g", shipped.strength_reduction.tolerance * 2) + " (default.prm's)",
                        scene_with(rock_toe_scene, [](Scene &scene) { scene.strength_reduction.tolerance *= 2; })});
  table.rows.push_back({"h = 0.5 m (the shipped mesh refined once)", scene_with(rock_toe_scene, [](Scene &scene) {
                          scene.geometry.global_refinement = 1;
                        })});
  return table;
}

/// This process's row of the ranks table; run under mpirun -np 1 and -np 2 and combine.
Table ranks_table(MPI_Comm communicator)
{
  const unsigned int ranks = dealii::Utilities::MPI::n_mpi_processes(communicator);
  return {"ranks_" + std::to_string(ranks),
          "Griffiths & Lane ex. 1 (h1.5 mesh, ref " + std::to_string(ranks_refinement) +
            ", Q2, MUMPS) on this many MPI ranks: error against Bishop–Morgenstern 1.380",
          "MPI ranks", factor_of_safety_error(griffiths_lane_bishop),
          {{std::to_string(ranks), griffiths_lane(ranks_refinement)}}};
}

/// The same for the erosion of the coarse dike's toe zone (no strength reduction): where it stops
/// and how long it takes on this many ranks.
Table erosion_ranks_table(MPI_Comm communicator)
{
  const unsigned int ranks = dealii::Utilities::MPI::n_mpi_processes(communicator);
  return {"erosion_ranks_" + std::to_string(ranks),
          "Dike (h = 2 m), suffusion zone at the downstream toe, erosion without strength reduction (Q2, MUMPS) "
          "on this many MPI ranks",
          "MPI ranks", [](const Scene &, const json &, MPI_Comm) { return std::optional<double>(); },
          {{std::to_string(ranks), scene_with(dike_toe_scene)}}, erosion_columns()};
}

std::vector<Table> tables_named(const std::string &name, const std::string &out_dir, MPI_Comm communicator)
{
  std::vector<Table> tables;
  const auto wanted = [&name](const std::string &key) { return name == key || name == "all"; };
  if (wanted("validation"))
    tables = validation_tables();
  if (wanted("method"))
    tables.push_back(method_table());
  if (wanted("path_controls"))
    tables.push_back(path_controls_table());
  if (wanted("mesh"))
    tables.push_back(mesh_table());
  if (wanted("degree"))
    tables.push_back(degree_table());
  if (wanted("increments"))
    tables.push_back(griffiths_lane_study<unsigned int>("increments", "gravity increments", {1, 2, 5, 10},
                                                        {study_refinement}, [](Scene &scene, unsigned int value) {
                                                          scene.gravity.increments = value;
                                                        }));
  if (wanted("tolerance"))
    tables.push_back(griffiths_lane_study<double>("tolerance", "bisection tolerance", {0.02, 0.01, 0.005, 0.0025},
                                                  {study_refinement}, [](Scene &scene, double value) {
                                                    scene.strength_reduction.tolerance = value;
                                                  }));
  if (wanted("iterations"))
    tables.push_back(griffiths_lane_study<unsigned int>("iterations", "Newton iteration ceiling", {15, 30, 60},
                                                        {study_refinement, ranks_refinement}, [](Scene &scene, unsigned int value) {
                                                          scene.solver.maximum_iterations = value;
                                                        }));
  if (wanted("solver"))
    tables.push_back(solver_table());
  if (wanted("ranks"))
  {
    tables.push_back(ranks_table(communicator));
    tables.push_back(erosion_ranks_table(communicator));
  }
  if (wanted("erosion"))
    tables.push_back(erosion_table(out_dir, communicator));
  if (wanted("erosion_fos"))
    tables.push_back(default_scene_table());
  if (wanted("rock_toe"))
    tables.push_back(rock_toe_table());
  return tables;
}
}  // namespace

int main(int argc, char **argv)
{
  // One thread per rank unless --threads asks for more: the tables compare settings and rank
  // counts, and on a few cores threads and ranks would fight and the times measure the fight.
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  const bool root = dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0;

  CLI::App app{"suffusion-fe-bench: FoS against mesh size, element degree, load increments, bisection "
               "tolerance, Newton ceiling and linear solver, with the wall time split (markdown tables). "
               "The ranks table: run under mpirun -np 1 and -np 2."};
  std::string table_name, out_dir = "/tmp/suffusion-fe-bench";
  unsigned int repeats = 1, threads = 1;
  app.add_option("--table", table_name, "The study")
    ->required()
    ->check(CLI::IsMember({"validation", "method", "path_controls", "mesh", "degree", "increments", "tolerance", "iterations", "solver",
                           "ranks", "erosion", "erosion_fos", "rock_toe", "all"}));
  app.add_option("--out-dir", out_dir, "Folder of the runs' outputs (scratch)");
  app.add_option("--repeat", repeats, "Runs per row; the row shows the run of median wall time")
    ->check(CLI::Range(1u, 100u));
  app.add_option("--threads", threads,
                 "Assembly threads per rank (suffusion-fe itself takes the node's cores over its ranks)")
    ->check(CLI::Range(1u, 1024u));
  app.set_version_flag("--version", std::string("suffusion-fe-bench ") + SUFFUSION_VERSION);
  try
  {
    app.parse(argc, argv);
  }
  catch (const CLI::ParseError &error)
  {
    const int code = app.exit(error, std::cout, std::cerr);
    return code == 0 ? 0 : 2;
  }

  try
  {
    dealii::MultithreadInfo::set_thread_limit(threads);
    const std::vector<Table> tables = tables_named(table_name, out_dir, MPI_COMM_WORLD);
    if (root)
      std::cout << "suffusion-fe-bench --table " << table_name << " on "
                << dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD) << " rank(s) × "
                << dealii::MultithreadInfo::n_threads() << " thread(s), " << repeats
                << " run(s) per row (median wall time); split times are the slowest rank's" << std::endl;
    for (const Table &table : tables)
      run_table(table, out_dir, repeats, MPI_COMM_WORLD);
    return 0;
  }
  catch (const SceneError &error)
  {
    if (root)
      std::cerr << "suffusion-fe-bench: " << error.what() << "\n";
    return 2;
  }
  catch (const std::exception &error)
  {
    std::cerr << "suffusion-fe-bench: " << error.what() << "\n";
    return 1;
  }
}
