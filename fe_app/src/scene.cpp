#include "suffusion/fe/scene.hpp"

#include "suffusion/fe/fields.hpp"

#include <deal.II/base/exceptions.h>
#include <deal.II/base/patterns.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <vector>

namespace suffusion::fe
{
using dealii::Patterns::Anything;
using dealii::Patterns::Bool;
using dealii::Patterns::Double;
using dealii::Patterns::Integer;
using dealii::Patterns::List;
using dealii::Patterns::Map;
using dealii::Patterns::Selection;
namespace Convert = dealii::Patterns::Tools;

namespace
{
template <typename T>
T convert(ParameterHandler &prm, const std::string &entry)
{
  return Convert::Convert<T>::to_value(prm.get(entry));
}

/// deal.II's exception text spans many lines with its own source location; a user needs the
/// one sentence that says what is wrong.
std::string one_line(const dealii::ExceptionBase &error)
{
  std::ostringstream info;
  error.print_info(info);
  std::string text = info.str();
  std::string folded;
  bool space = false;
  for (const char c : text)
  {
    // Any control character is a blank: a scene of binary garbage is quoted back on one line.
    const bool blank = static_cast<unsigned char>(c) <= ' ';
    if (blank)
      space = !folded.empty();
    else
    {
      if (space)
        folded += ' ';
      folded += c;
      space = false;
    }
  }
  if (folded.rfind("The violated condition was:", 0) == 0 || folded.empty())
    folded = error.get_exc_name();
  return folded;
}

/// deal.II's refusal of a value ("Line <33> of file <scene.prm>: The entry value nan for the entry
/// named Box size does not match the given pattern: [...]") as the user reads the scene:
/// "Geometry/Box size: 'nan' does not match [...]". Other messages are returned as they are.
std::string entry_refusal(const std::string &path, const std::string &message)
{
  static const std::regex pattern(
    R"(Line <(\d+)> of file <[^>]*>: The entry value ?(.*) for the entry named (.*) does not match the given pattern: (.*))");
  std::smatch match;
  if (!std::regex_match(message, match, pattern))
    return message;
  // The subsections open at that line name the entry's section.
  const int line_number = std::stoi(match[1]);
  std::vector<std::string> sections;
  std::ifstream in(path);
  std::string line;
  for (int number = 1; number < line_number && std::getline(in, line); ++number)
  {
    std::istringstream words(line);
    std::string word;
    words >> word;
    if (word == "subsection")
    {
      std::string name;
      std::getline(words >> std::ws, name);
      name = name.substr(0, name.find('#'));
      sections.push_back(name.substr(0, name.find_last_not_of(" \t\r") + 1));
    }
    else if (word == "end" && !sections.empty())
      sections.pop_back();
  }
  std::string entry;
  for (const std::string &section : sections)
    entry += section + "/";
  return entry + match[3].str() + ": '" + match[2].str() + "' does not match " + match[4].str();
}
}  // namespace

void GeometryParameters::declare(ParameterHandler &prm)
{
  prm.enter_subsection("Geometry");
  prm.declare_entry("Source", "gmsh", Selection("gmsh|box"),
                    "Where the mesh comes from: a gmsh file (MSH 2.2; numbered physical surfaces "
                    "become material ids, numbered physical curves boundary ids), or a built-in "
                    "box with material id 1, base id 1, left id 2, right id 3, top id 4 (3D: "
                    "front 5, back 6).");
  prm.declare_entry("Mesh file", "", Anything(),
                    "The gmsh mesh (Source = gmsh), relative to the scene file or the repository "
                    "root.");
  prm.declare_entry("Box size", "1, 10", List(Double(0, 1e6), 2, 3),
                    "Box: its extent along x, y (, z) [m]; the base is at y = 0.");
  prm.declare_entry("Box cells", "1, 10", List(Integer(1, 10000), 2, 3),
                    "Box: cells along x, y (, z).");
  prm.declare_entry("Global refinement", "0", Integer(0, 8),
                    "Times every cell is split before the run (mesh convergence studies).");
  prm.declare_entry("Extrusion length", "0", Double(0, 1e6),
                    "3D from a plane mesh: the gmsh mesh is a 2D cross-section in x, y, extruded "
                    "along z from 0 to this length [m] (0: the mesh is read as it is). Its faces "
                    "keep their boundary ids along z; the end faces z = 0 and z = length get "
                    "boundary ids 5 and 6 (as the box's front and back).");
  prm.declare_entry("Extrusion layers", "4", Integer(1, 10000),
                    "Extrusion: layers of cells along z.");
  prm.declare_entry("Monitor point", "0, 0", List(Double(), 2, 3),
                    "The point whose displacement is reported and watched for runaway (the "
                    "crest): the nearest mesh vertex is used.");
  prm.leave_subsection();
}

void GeometryParameters::parse(ParameterHandler &prm)
{
  prm.enter_subsection("Geometry");
  source = prm.get("Source") == "box" ? MeshSource::box : MeshSource::gmsh;
  mesh_file = prm.get("Mesh file");
  box_size = convert<std::vector<double>>(prm, "Box size");
  box_cells = convert<std::vector<unsigned int>>(prm, "Box cells");
  global_refinement = prm.get_integer("Global refinement");
  extrusion_length = prm.get_double("Extrusion length");
  extrusion_layers = prm.get_integer("Extrusion layers");
  monitor_point = convert<std::vector<double>>(prm, "Monitor point");
  prm.leave_subsection();
}

void MaterialParameters::declare(ParameterHandler &prm)
{
  prm.enter_subsection("Materials");
  prm.declare_entry("Cards", "", Map(Integer(0, 255), Anything()),
                    "The material card of each material id, as 'id: path, id: path'; paths "
                    "relative to the scene file or the repository root. Every material id of the "
                    "mesh needs one.");
  prm.declare_entry("Unit weights", "", Map(Integer(0, 255), Double(0, 1e6)),
                    "Unit weight above the phreatic surface [N/m³] of each material id "
                    "('id: weight, ...').");
  prm.declare_entry("Saturated unit weights", "", Map(Integer(0, 255), Double(0, 1e6)),
                    "Unit weight below the phreatic surface [N/m³] ('id: weight, ...'); a material "
                    "id not listed keeps its unit weight.");
  prm.leave_subsection();
}

void MaterialParameters::parse(ParameterHandler &prm)
{
  prm.enter_subsection("Materials");
  for (const auto &[id, path] : convert<std::map<unsigned int, std::string>>(prm, "Cards"))
    cards[id] = path;
  for (const auto &[id, weight] : convert<std::map<unsigned int, double>>(prm, "Unit weights"))
    unit_weight[id] = weight;
  for (const auto &[id, weight] : convert<std::map<unsigned int, double>>(prm, "Saturated unit weights"))
    saturated_unit_weight[id] = weight;
  prm.leave_subsection();
}

void BoundaryParameters::declare(ParameterHandler &prm)
{
  prm.enter_subsection("Boundary conditions");
  prm.declare_entry("Fixed", "1", List(Integer(0, 255)),
                    "Boundary ids where every displacement component is zero (the base).");
  prm.declare_entry("Rollers", "2", List(Integer(0, 255)),
                    "Boundary ids where the displacement normal to the boundary is zero (the "
                    "sides); the faces must be normal to a coordinate axis.");
  prm.declare_entry("Periodic x", "", List(Integer(0, 255), 0, 2),
                    "Two boundary ids whose faces match by a translation along x: the displacement "
                    "is periodic there (an infinite slope as a periodic layer).");
  prm.declare_entry("Surface pressure", "", Map(Integer(0, 255), Double(-1e9, 1e9)),
                    "A uniform pressure [Pa] on the faces of boundary ids ('id: pressure, ...'), "
                    "compression positive, normal to each face: a surcharge on the crest, or the "
                    "axial stress of a test specimen. It is applied with the self weight (ramped "
                    "with it in the gravity stage) and stays through the later stages.");
  prm.leave_subsection();
}

void BoundaryParameters::parse(ParameterHandler &prm)
{
  prm.enter_subsection("Boundary conditions");
  for (const unsigned int id : convert<std::vector<unsigned int>>(prm, "Fixed"))
    fixed.push_back(id);
  for (const unsigned int id : convert<std::vector<unsigned int>>(prm, "Rollers"))
    rollers.push_back(id);
  for (const unsigned int id : convert<std::vector<unsigned int>>(prm, "Periodic x"))
    periodic_x.push_back(id);
  for (const auto &[id, pressure] : convert<std::map<unsigned int, double>>(prm, "Surface pressure"))
    surface_pressure[id] = pressure;
  prm.leave_subsection();
}

void PorePressureParameters::declare(ParameterHandler &prm)
{
  prm.enter_subsection("Pore pressure");
  prm.declare_entry("Phreatic surface", "", Anything(),
                    "The phreatic polyline 'x, y; x, y; ...' (x increasing): u_w is hydrostatic "
                    "below it and zero above; beyond its ends it continues level. Empty: dry, "
                    "unless an expression is given.");
  prm.declare_entry("Expression", "", Anything(),
                    "u_w(x, y[, z]) [Pa, compression positive] instead of a phreatic surface "
                    "(deal.II FunctionParser syntax; the soil counts as saturated where u_w > 0).");
  prm.declare_entry("Water unit weight", "9810", Double(1, 1e5), "γ_w [N/m³].");
  prm.declare_entry("Suction cap", "0", Double(0, 1e6),
                    "Capillary suction above the phreatic surface [Pa]: γ_w times the height above "
                    "it, capped at this (everywhere this, in a scene without a phreatic surface). "
                    "It is the fill's suction from placement: present before gravity loading, it "
                    "confines the skeleton at the free surfaces (an apparent cohesion).");
  prm.declare_entry("Minimum suction", "0", Double(0, 1e6),
                    "A suction kept everywhere, below the phreatic surface too [Pa]: an apparent "
                    "cohesion c' ≈ s tanφ that keeps the effective confinement, and with it the "
                    "stiffness of a pressure-dependent law, above zero at the free and the "
                    "submerged faces. A regularisation, as the small cohesion advised for "
                    "cohesionless soils in strength-reduction analyses; 0 = none.");
  prm.declare_entry("Reservoir boundaries", "", List(Integer(0, 255)),
                    "Boundary ids in contact with free water (the upstream face and ground): "
                    "the water pressure u_w pushes on them.");
  prm.leave_subsection();
}

void PorePressureParameters::parse(ParameterHandler &prm)
{
  prm.enter_subsection("Pore pressure");
  phreatic_surface = prm.get("Phreatic surface");
  expression = prm.get("Expression");
  water_unit_weight = prm.get_double("Water unit weight");
  suction_cap = prm.get_double("Suction cap");
  minimum_suction = prm.get_double("Minimum suction");
  for (const unsigned int id : convert<std::vector<unsigned int>>(prm, "Reservoir boundaries"))
    reservoir_boundaries.push_back(id);
  prm.leave_subsection();
}

void ErosionParameters::declare(ParameterHandler &prm)
{
  prm.enter_subsection("Erosion");
  prm.declare_entry("Enabled", "false", Bool(), "Erosion stages after gravity loading.");
  prm.declare_entry("Eroded fraction", "", Anything(),
                    "fe(x, y[, z], t) as an expression (deal.II FunctionParser syntax); empty: "
                    "the zone below.");
  prm.declare_entry("Zone polygon", "", Anything(),
                    "The suffusion zone as a polygon 'x, y; x, y; ...' in the x–y plane (in 3D "
                    "a prism along z, limited by Zone z range).");
  prm.declare_entry("Zone z range", "", List(Double(), 0, 2),
                    "3D: 'z_min, z_max' of the zone's prism; empty: the whole length.");
  prm.declare_entry("Zone material id", "-1", Integer(-1, 255),
                    "The suffusion zone as the cells of a material id (instead of a polygon).");
  prm.declare_entry("Zone history", "0, 0; 1, 0.1", Anything(),
                    "fe inside the zone against time, 't, fe; t, fe; ...': linear between, "
                    "constant after the last.");
  prm.declare_entry("End time", "1", Double(0, 1e9), "Erosion runs from t = 0 to this.");
  prm.declare_entry("First step", "0.05", Double(0, 1e9), "The first time step.");
  prm.declare_entry("Minimum step", "1e-4", Double(0, 1e9),
                    "Steps are halved on failure down to this; below it the dike has no "
                    "equilibrium.");
  prm.declare_entry("Maximum step", "0.1", Double(0, 1e9), "Steps grow after easy solves up to this.");
  prm.declare_entry("Strength reduction times", "", List(Double(0, 1e9)),
                    "Times at which the factor of safety is computed (besides before erosion "
                    "and just before failure).");
  prm.declare_entry("Runaway rate ratio", "10", Double(1, 1e9),
                    "Failure needs the monitor's displacement per unit time to have grown by "
                    "this factor over its rate in the first erosion step.");
  prm.declare_entry("Failure factor of safety", "1.1", Double(1, 2),
                    "Without a runaway monitor, no equilibrium at the minimum step counts as the "
                    "dike failing when the factor of safety of the last converged state is at "
                    "most this (the upper end of the consistency bound [0.95, 1.10]); a larger "
                    "one says the stop was local or numerical. Needs strength reduction.");
  prm.declare_entry("Output every", "1", Integer(1, 100000),
                    "A VTU every this many accepted erosion steps (and at the end).");
  prm.leave_subsection();
}

void ErosionParameters::parse(ParameterHandler &prm)
{
  prm.enter_subsection("Erosion");
  enabled = prm.get_bool("Enabled");
  expression = prm.get("Eroded fraction");
  zone_polygon = prm.get("Zone polygon");
  zone_material_id = prm.get_integer("Zone material id");
  zone_z_range = convert<std::vector<double>>(prm, "Zone z range");
  zone_history = prm.get("Zone history");
  end_time = prm.get_double("End time");
  first_step = prm.get_double("First step");
  minimum_step = prm.get_double("Minimum step");
  maximum_step = prm.get_double("Maximum step");
  strength_reduction_times = convert<std::vector<double>>(prm, "Strength reduction times");
  runaway_rate_ratio = prm.get_double("Runaway rate ratio");
  output_every = prm.get_integer("Output every");
  failure_factor_of_safety = prm.get_double("Failure factor of safety");
  prm.leave_subsection();
}

void GravityParameters::declare(ParameterHandler &prm)
{
  prm.enter_subsection("Gravity");
  prm.declare_entry("Slope angle", "0", Double(-60, 60),
                    "Angle of the x axis to the horizontal [degrees]: gravity is tilted by it "
                    "(an infinite slope in slope-aligned coordinates). 0: gravity along -y.");
  prm.declare_entry("Increments", "1", Integer(1, 1000),
                    "Equal load steps in which gravity is switched on (cut back automatically "
                    "where Newton fails).");
  prm.leave_subsection();
}

void GravityParameters::parse(ParameterHandler &prm)
{
  prm.enter_subsection("Gravity");
  slope_angle_deg = prm.get_double("Slope angle");
  increments = prm.get_integer("Increments");
  prm.leave_subsection();
}

void StrengthReductionParameters::declare(ParameterHandler &prm)
{
  prm.enter_subsection("Strength reduction");
  prm.declare_entry("Enabled", "true", Bool(),
                    "Find the factor of safety after gravity loading.");
  prm.declare_entry("Tolerance", "0.005", Double(1e-4, 0.5),
                    "Half-width of the final bracket: the factor of safety is known to within "
                    "this.");
  prm.declare_entry("First increment", "0.25", Double(1e-3, 10),
                    "The first trial is F = 1 + this; the increment doubles until a trial fails, "
                    "then the bracket is bisected.");
  prm.declare_entry("Maximum factor", "10", Double(1, 1000),
                    "Trials stop here: a slope that holds at this F reports it as a lower bound.");
  prm.declare_entry("Runaway ratio", "100", Double(1, 1e9),
                    "A trial fails when the monitor point moves by more than this multiple of "
                    "its displacement under gravity, even where Newton still converges.");
  prm.declare_entry("Path", "auto", Selection("auto|continued|rebuilt"),
                    "How a trial F is reached. continued: F ramps up from the current state "
                    "(laws without hardening memory: Mohr-Coulomb, linear elastic). rebuilt: each "
                    "trial starts again from the initial state with the strengths divided by F "
                    "and goes through gravity loading and the erosion history up to the current "
                    "time (a hardening law such as Chang-Hicher, whose current state lies outside "
                    "the reduced law's asymptotes). auto: rebuilt when a material's law hardens "
                    "to an asymptote, continued otherwise.");
  prm.declare_entry("Rebuilt trial halvings", "4", Integer(0, 30),
                    "A rebuilt trial fails when a gravity or erosion step halved this many times "
                    "below the scene's first step finds no equilibrium (fewer halvings: cheaper "
                    "failing trials, F conservative by about the bisection's last step), or below "
                    "the smallest step the run itself took; two halvings more where a trial at a "
                    "larger F got further.");
  prm.declare_entry("Reuse trials", "true", Bool(),
                    "Rebuilt trials land on every strength-reduction time, so a trial at F for a "
                    "later time begins with the trial at F for an earlier one: true goes on from "
                    "the state where that trial stopped (kept in memory, one copy of the "
                    "quadrature-point states per factor that held), and an F that failed earlier "
                    "fails again without a solve. The same answers as false, which rebuilds every "
                    "trial from the initial state.");
  prm.leave_subsection();
}

void StrengthReductionParameters::parse(ParameterHandler &prm)
{
  prm.enter_subsection("Strength reduction");
  enabled = prm.get_bool("Enabled");
  tolerance = prm.get_double("Tolerance");
  first_increment = prm.get_double("First increment");
  maximum_factor = prm.get_double("Maximum factor");
  runaway_ratio = prm.get_double("Runaway ratio");
  const std::string path_name = prm.get("Path");
  path = path_name == "rebuilt"     ? ReductionPath::rebuilt
         : path_name == "continued" ? ReductionPath::continued
                                    : ReductionPath::automatic;
  rebuilt_trial_halvings = prm.get_integer("Rebuilt trial halvings");
  reuse_trials = prm.get_bool("Reuse trials");
  prm.leave_subsection();
}

void LimitPointParameters::declare(ParameterHandler &prm)
{
  prm.enter_subsection("Limit point");
  prm.declare_entry("Method", "continuation", Selection("continuation|failed trial"),
                    "continuation: each factor of safety is the limit of the strength reduction "
                    "factor lambda along a path on which the work of the loads omega = f.u is "
                    "prescribed and lambda solved for, from the current state; the erosion's "
                    "failure is the peak of t along the same kind of path past the last erosion "
                    "step that converged. failed trial: bisection on trials (Strength reduction), "
                    "and the erosion's failure where its steps stop converging.");
  prm.declare_entry("First step", "0.05", Double(1e-4, 1),
                    "The path's first steps prescribe lambda, from 1 by this, doubling after easy "
                    "solves, while the dike is stiff to the reduction (there lambda barely moves "
                    "the work and cannot be solved for).");
  prm.declare_entry("Bend", "0.5", Double(1e-3, 1),
                    "The path turns to work control when the secant d lambda / d omega has fallen "
                    "below this fraction of its first value, or a step with lambda prescribed fails.");
  prm.declare_entry("Flat slope", "1e-3", Double(1e-8, 0.5),
                    "The limit is reached where d lambda / d omega (or dt / d omega) has fallen "
                    "below this fraction of the path's first slope ...");
  prm.declare_entry("Factor tolerance", "1e-3", Double(1e-6, 0.1),
                    "... and the last step moved lambda by less than this; a fall of lambda by "
                    "more than this from its largest value is a peak.");
  prm.declare_entry("Time tolerance", "1e-3", Double(1e-8, 0.1),
                    "The same for t along the erosion's path, as a fraction of the end time.");
  prm.declare_entry("Minimum work step", "1e-3", Double(1e-9, 1),
                    "A step that finds no equilibrium is retried with half the work step, down to "
                    "this fraction of the path's first; below it the path stops and reports that "
                    "no limit was reached, and where.");
  prm.declare_entry("Maximum steps", "60", Integer(2, 10000), "Steps of one path at most.");
  prm.declare_entry("Perturbation", "1e-6", Double(1e-10, 1e-2),
                    "Relative step of the finite difference that gives the derivative of the "
                    "residual with respect to lambda or t.");
  prm.leave_subsection();
}

void LimitPointParameters::parse(ParameterHandler &prm)
{
  prm.enter_subsection("Limit point");
  method = prm.get("Method") == "failed trial" ? StabilityMethod::failed_trial : StabilityMethod::continuation;
  first_step = prm.get_double("First step");
  bend = prm.get_double("Bend");
  flat_slope = prm.get_double("Flat slope");
  factor_tolerance = prm.get_double("Factor tolerance");
  time_tolerance = prm.get_double("Time tolerance");
  minimum_work_step = prm.get_double("Minimum work step");
  maximum_steps = prm.get_integer("Maximum steps");
  perturbation = prm.get_double("Perturbation");
  prm.leave_subsection();
}

void SolverParameters::declare(ParameterHandler &prm)
{
  prm.enter_subsection("Solver");
  prm.declare_entry("Residual tolerance", "1e-8", Double(1e-14, 1e-2),
                    "Newton has converged when the residual norm is below this times the norm of "
                    "the full gravity load.");
  prm.declare_entry("Maximum iterations", "30", Integer(1, 1000),
                    "Newton iterations per step before the step is cut back.");
  prm.declare_entry("Line search steps", "4", Integer(0, 20),
                    "Halvings of a Newton correction that increases the residual.");
  prm.declare_entry("Stall iterations", "0", Integer(0, 1000),
                    "Newton gives up on a step when this many iterations in a row have not lowered "
                    "the smallest residual so far, and the step is cut back as after the iteration "
                    "ceiling (near a limit load the residual of a step that will not converge "
                    "cycles instead of falling; see fe_app/docs/design.md). 0: only the ceiling.");
  prm.declare_entry("Minimum step fraction", "1e-3", Double(1e-9, 1),
                    "A stage's step is halved on failure down to this fraction of its first step; "
                    "below it the stage has found no equilibrium.");
  prm.declare_entry("Direct solver ranks", "0", Integer(0, 100000),
                    "MUMPS factors on this many ranks (the matrix is gathered onto them); 0: all "
                    "(distributed). The assembly and the law updates run on every rank either way.");
  prm.declare_entry("Linear solver", "auto", Selection("auto|direct|gmres-amg"),
                    "direct: MUMPS (Trilinos Amesos); gmres-amg: GMRES with ML algebraic multigrid "
                    "given the rigid-body modes; auto: direct in 2D, gmres-amg in 3D.");
  prm.leave_subsection();
}

void SolverParameters::parse(ParameterHandler &prm)
{
  prm.enter_subsection("Solver");
  residual_tolerance = prm.get_double("Residual tolerance");
  maximum_iterations = prm.get_integer("Maximum iterations");
  line_search_steps = prm.get_integer("Line search steps");
  stall_iterations = prm.get_integer("Stall iterations");
  minimum_step_fraction = prm.get_double("Minimum step fraction");
  const std::string solver_name = prm.get("Linear solver");
  linear_solver = solver_name == "direct"      ? LinearSolver::direct
                  : solver_name == "gmres-amg" ? LinearSolver::gmres_amg
                                               : LinearSolver::automatic;
  direct_solver_ranks = prm.get_integer("Direct solver ranks");
  prm.leave_subsection();
}

void OutputParameters::declare(ParameterHandler &prm)
{
  prm.enter_subsection("Output");
  prm.declare_entry("VTU", "true", Bool(), "Write solution-NNNN.pvtu/.vtu for ParaView.");
  prm.declare_entry("Mechanism picture", "true", Bool(),
                    "Draw mechanism.png (needs /usr/bin/python3 with matplotlib).");
  prm.declare_entry("Verbose", "false", Bool(), "Print the residual norm of every Newton iteration.");
  prm.leave_subsection();
}

void OutputParameters::parse(ParameterHandler &prm)
{
  prm.enter_subsection("Output");
  write_vtu = prm.get_bool("VTU");
  mechanism_picture = prm.get_bool("Mechanism picture");
  verbose = prm.get_bool("Verbose");
  prm.leave_subsection();
}

void Scene::declare(ParameterHandler &prm)
{
  prm.declare_entry("Dimension", "2", Integer(2, 3), "2: plane strain; 3: three-dimensional.");
  prm.declare_entry("Element degree", "2", Integer(1, 3),
                    "Polynomial degree of the displacement (Q1 locks in plastic flow; see "
                    "fe_app/docs/validation.md).");
  GeometryParameters::declare(prm);
  MaterialParameters::declare(prm);
  BoundaryParameters::declare(prm);
  PorePressureParameters::declare(prm);
  ErosionParameters::declare(prm);
  GravityParameters::declare(prm);
  StrengthReductionParameters::declare(prm);
  LimitPointParameters::declare(prm);
  SolverParameters::declare(prm);
  OutputParameters::declare(prm);
}

const char *to_string(LinearSolver solver)
{
  switch (solver)
  {
    case LinearSolver::direct: return "direct";
    case LinearSolver::gmres_amg: return "gmres-amg";
    case LinearSolver::automatic: break;
  }
  return "auto";
}

std::string resolve_scene_path(const std::string &value, const std::string &scene_directory,
                               const std::string &scene_file, const std::string &entry)
{
  namespace fs = std::filesystem;
  if (value.empty())
    throw SceneError(scene_file + ": " + entry + ": no file named");
  const fs::path path(value);
  std::vector<fs::path> candidates;
  if (path.is_absolute())
    candidates = {path};
  else
    candidates = {fs::path(scene_directory) / path, fs::path(SUFFUSION_SOURCE_DIR) / path};
  for (const fs::path &candidate : candidates)
    if (fs::is_regular_file(candidate))
      return candidate.lexically_normal().string();
  throw SceneError(scene_file + ": " + entry + ": cannot find '" + value +
                   "' (looked beside the scene and in the repository root)");
}

Scene Scene::read(const std::string &path)
{
  std::ifstream in(path);
  if (!in)
    throw SceneError(path + ": cannot open the scene file");
  ParameterHandler prm;
  declare(prm);
  try
  {
    prm.parse_input(in, path);
  }
  catch (const dealii::ExceptionBase &error)
  {
    throw SceneError(path + ": " + entry_refusal(path, one_line(error)));
  }

  Scene scene;
  scene.file = path;
  scene.directory = std::filesystem::path(path).parent_path().string();
  scene.dimension = prm.get_integer("Dimension");
  scene.element_degree = prm.get_integer("Element degree");
  scene.geometry.parse(prm);
  scene.materials.parse(prm);
  scene.boundaries.parse(prm);
  scene.pore_pressure.parse(prm);
  scene.erosion.parse(prm);
  scene.gravity.parse(prm);
  scene.strength_reduction.parse(prm);
  scene.limit_point.parse(prm);
  scene.solver.parse(prm);
  scene.output.parse(prm);

  // Checks that no single pattern can express.
  const auto fail = [&](const std::string &entry, const std::string &reason) {
    throw SceneError(path + ": " + entry + ": " + reason);
  };
  if (scene.limit_point.method == StabilityMethod::continuation && scene.strength_reduction.path == ReductionPath::rebuilt)
    fail("Strength reduction/Path", "rebuilt trials are the bisection's: needs Limit point/Method = failed trial "
                                    "(the continuation reduces the strength from the current state)");
  if (scene.geometry.extrusion_length > 0 && (scene.geometry.source != MeshSource::gmsh || scene.dimension != 3))
    fail("Geometry/Extrusion length", "extrudes a plane gmsh mesh into 3D: needs Source = gmsh and Dimension = 3");
  if (scene.geometry.source == MeshSource::gmsh)
    scene.geometry.mesh_file =
      resolve_scene_path(scene.geometry.mesh_file, scene.directory, path, "Geometry/Mesh file");
  else
  {
    if (scene.geometry.box_size.size() != scene.dimension)
      fail("Geometry/Box size", "needs " + std::to_string(scene.dimension) + " values");
    if (scene.geometry.box_cells.size() != scene.dimension)
      fail("Geometry/Box cells", "needs " + std::to_string(scene.dimension) + " values");
  }
  if (scene.geometry.monitor_point.size() != scene.dimension)
    fail("Geometry/Monitor point", "needs " + std::to_string(scene.dimension) + " coordinates");
  if (scene.materials.cards.empty())
    fail("Materials/Cards", "no material card given");
  for (auto &[id, card] : scene.materials.cards)
  {
    card = resolve_scene_path(card, scene.directory, path, "Materials/Cards (id " + std::to_string(id) + ")");
    if (scene.materials.unit_weight.count(id) == 0)
      fail("Materials/Unit weights", "no unit weight for material id " + std::to_string(id));
  }
  for (const auto &[id, weight] : scene.materials.unit_weight)
    if (scene.materials.cards.count(id) == 0)
      fail("Materials/Unit weights", "material id " + std::to_string(id) + " has no card");
  for (const auto &[id, weight] : scene.materials.saturated_unit_weight)
    if (scene.materials.cards.count(id) == 0)
      fail("Materials/Saturated unit weights", "material id " + std::to_string(id) + " has no card");
  for (const auto &[id, weight] : scene.materials.unit_weight)
    if (scene.materials.saturated_unit_weight.count(id) == 0)
      scene.materials.saturated_unit_weight[id] = weight;
  if (!scene.pore_pressure.phreatic_surface.empty() && !scene.pore_pressure.expression.empty())
    fail("Pore pressure/Expression", "give a phreatic surface or an expression, not both");
  const ErosionParameters &erosion = scene.erosion;
  if (erosion.enabled)
  {
    const bool zone = !erosion.zone_polygon.empty() || erosion.zone_material_id >= 0;
    if (erosion.expression.empty() && !zone)
      fail("Erosion/Eroded fraction", "erosion is enabled but neither an expression nor a zone is given");
    if (!erosion.expression.empty() && zone)
      fail("Erosion/Eroded fraction", "give an expression or a zone (Zone polygon, Zone material id), not both");
    if (!erosion.zone_polygon.empty() && erosion.zone_material_id >= 0)
      fail("Erosion/Zone polygon", "give a polygon or a material id, not both");
    if (!erosion.zone_z_range.empty() && erosion.zone_z_range.size() != 2)
      fail("Erosion/Zone z range", "needs two values: z_min, z_max");
    if (!(erosion.end_time > 0))
      fail("Erosion/End time", "must be positive");
    if (!(erosion.minimum_step > 0 && erosion.minimum_step <= erosion.first_step &&
          erosion.first_step <= erosion.maximum_step))
      fail("Erosion/First step", "needs 0 < Minimum step <= First step <= Maximum step");
    for (const double t : erosion.strength_reduction_times)
      if (t > erosion.end_time)
        fail("Erosion/Strength reduction times", "t = " + std::to_string(t) + " lies after the end time");
  }
  // Pair lists are free text to ParameterHandler: read here, so that a bad one (nan, abc) is refused
  // before a run (and by --check) even where the scene does not use it.
  parse_pairs(scene.pore_pressure.phreatic_surface, path, "Pore pressure/Phreatic surface");
  parse_pairs(erosion.zone_polygon, path, "Erosion/Zone polygon");
  parse_pairs(erosion.zone_history, path, "Erosion/Zone history");
  if (!scene.boundaries.periodic_x.empty() && scene.boundaries.periodic_x.size() != 2)
    fail("Boundary conditions/Periodic x", "needs two boundary ids");
  return scene;
}
}  // namespace suffusion::fe
