#pragma once
// A scene: everything a run needs, read from a deal.II parameter file. Each part declares and
// parses its own subsection (the style of deal.II's step-44 and of ASPECT), so that
// `--print-parameters` documents every entry with its default.

#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/types.h>

#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace suffusion::fe
{
using dealii::ParameterHandler;

/// A bad scene: the message names the file, the entry and the reason (exit code 2).
class SceneError : public std::runtime_error
{
public:
  using std::runtime_error::runtime_error;
};

/// The choices of the scene's selection entries, read once from their names.
enum class MeshSource
{
  gmsh,  ///< a gmsh .msh file
  box    ///< deal.II's subdivided box
};
enum class ReductionPath
{
  automatic,  ///< "auto": rebuilt when a law hardens to an asymptote, continued otherwise
  continued,  ///< F ramps from the current state
  rebuilt     ///< each trial from the initial state through gravity and the erosion history
};
enum class StabilityMethod
{
  continuation,  ///< limits of work-controlled paths (limit_path.hpp)
  failed_trial   ///< "failed trial": bisection on trials, the erosion's stop where Newton stalls
};
enum class LinearSolver
{
  automatic,  ///< "auto": direct in 2D, gmres-amg in 3D
  direct,     ///< MUMPS through Trilinos Amesos
  gmres_amg   ///< "gmres-amg": GMRES with ML algebraic multigrid
};
/// The entry's spelling of a choice ("gmres-amg", "auto", ...).
const char *to_string(LinearSolver solver);

struct GeometryParameters
{
  MeshSource source = MeshSource::gmsh;
  std::string mesh_file;  ///< resolved path (gmsh)
  std::vector<double> box_size;  ///< box: extent in x, y (, z) [m]
  std::vector<unsigned int> box_cells;  ///< box: cells per direction
  unsigned int global_refinement = 0;
  /// A plane (2D) gmsh section extruded along z over [0, length] in `layers` layers of cells, in
  /// 3D: a dike section of finite length from its cross-section. Length 0: no extrusion.
  double extrusion_length = 0;
  unsigned int extrusion_layers = 1;
  std::vector<double> monitor_point;  ///< where runaway displacement is watched

  static void declare(ParameterHandler &prm);
  void parse(ParameterHandler &prm);
};

struct MaterialParameters
{
  std::map<dealii::types::material_id, std::string> cards;  ///< resolved card paths
  std::map<dealii::types::material_id, double> unit_weight;            ///< above the phreatic surface [N/m³]
  std::map<dealii::types::material_id, double> saturated_unit_weight;  ///< below it [N/m³]

  static void declare(ParameterHandler &prm);
  void parse(ParameterHandler &prm);
};

struct PorePressureParameters
{
  std::string phreatic_surface;  ///< "x, y; x, y; ..." (hydrostatic below), or empty
  std::string expression;        ///< u_w(x, y[, z]) [Pa], or empty
  double water_unit_weight = 9810;
  /// Capillary suction above the phreatic surface: γ_w times the height above it, capped here [Pa].
  double suction_cap = 0;
  /// Suction kept everywhere, below the phreatic surface too: a regularising apparent cohesion [Pa].
  double minimum_suction = 0;
  /// Faces loaded by free water (a reservoir): the traction u_w n pushes on them.
  std::vector<dealii::types::boundary_id> reservoir_boundaries;

  static void declare(ParameterHandler &prm);
  void parse(ParameterHandler &prm);
};

struct ErosionParameters
{
  bool enabled = false;
  std::string expression;     ///< fe(x, y[, z], t), or empty for a zone
  std::string zone_polygon;   ///< "x, y; ..." in the x–y plane
  int zone_material_id = -1;  ///< the zone as a material id instead of a polygon
  std::vector<double> zone_z_range;  ///< 3D: the polygon's prism spans this z range (empty: all)
  std::string zone_history;   ///< "t, fe; t, fe; ..." linear between, constant after
  double end_time = 1;
  double first_step = 0.05, minimum_step = 1e-4, maximum_step = 0.1;
  std::vector<double> strength_reduction_times;  ///< factor of safety at these t
  /// Failure needs the monitor's displacement rate to have grown this much over its first rate.
  double runaway_rate_ratio = 10;
  unsigned int output_every = 1;  ///< a VTU every N accepted steps (and the last)
  /// No equilibrium without runaway is a failure when the factor of safety there is at most this.
  double failure_factor_of_safety = 1.1;

  static void declare(ParameterHandler &prm);
  void parse(ParameterHandler &prm);
};

struct BoundaryParameters
{
  std::vector<dealii::types::boundary_id> fixed;    ///< every displacement component zero
  std::vector<dealii::types::boundary_id> rollers;  ///< the normal displacement zero
  /// Two boundary ids whose faces are identified by a translation along x (the infinite slope).
  std::vector<dealii::types::boundary_id> periodic_x;
  /// A uniform pressure on the faces of a boundary id [Pa], compression positive: a surcharge
  /// (a crest road, a berm) or the cell pressure of a test specimen.
  std::map<dealii::types::boundary_id, double> surface_pressure;

  static void declare(ParameterHandler &prm);
  void parse(ParameterHandler &prm);
};

struct GravityParameters
{
  /// Angle of the ground (x axis) to the horizontal: gravity is tilted by it so that an
  /// infinite slope can be modelled as a periodic layer in slope-aligned coordinates.
  double slope_angle_deg = 0;
  unsigned int increments = 1;

  static void declare(ParameterHandler &prm);
  void parse(ParameterHandler &prm);
};

struct StrengthReductionParameters
{
  bool enabled = true;
  double tolerance = 0.005;       ///< half-width of the final bracket of F
  double first_increment = 0.25;  ///< the first trial is 1 + this; grown until a trial fails
  double maximum_factor = 10;
  /// A trial fails when the monitor moves by more than this multiple of its displacement under
  /// gravity: the mechanism has formed even if Newton still converges.
  double runaway_ratio = 100;
  ReductionPath path = ReductionPath::automatic;
  /// A rebuilt trial's steps stop at the first step over 2^this.
  unsigned int rebuilt_trial_halvings = 4;
  /// A rebuilt trial at an F tried for an earlier time goes on from that trial (TrialHistory).
  bool reuse_trials = true;

  static void declare(ParameterHandler &prm);
  void parse(ParameterHandler &prm);
};

/// How the factors of safety and the erosion failure are found, and the controls of their paths.
struct LimitPointParameters
{
  StabilityMethod method = StabilityMethod::continuation;
  double first_step = 0.05;         ///< of λ, prescribed, before the work control
  double bend = 0.5;                ///< work control once dλ/dω falls below this times its first value
  double flat_slope = 1e-3;         ///< the plateau: dλ/dω below this times its first value
  double factor_tolerance = 1e-3;   ///< and the last step moved λ by less than this
  double time_tolerance = 1e-3;     ///< the erosion's peak: t fell by this times the end time
  double minimum_work_step = 1e-3;  ///< of the first work step
  unsigned int maximum_steps = 60;
  double perturbation = 1e-6;       ///< relative step of the finite difference ∂R/∂p

  static void declare(ParameterHandler &prm);
  void parse(ParameterHandler &prm);
};

struct SolverParameters
{
  double residual_tolerance = 1e-8;  ///< ‖R‖ relative to the full gravity load
  unsigned int maximum_iterations = 30;
  unsigned int line_search_steps = 4;
  /// Newton gives up on a step when this many iterations in a row have not lowered the smallest
  /// residual so far (0: only the iteration ceiling stops it).
  unsigned int stall_iterations = 0;
  double minimum_step_fraction = 1e-3;  ///< of the stage's first step
  LinearSolver linear_solver = LinearSolver::automatic;
  unsigned int direct_solver_ranks = 0; ///< MUMPS runs on this many ranks (0: all)

  static void declare(ParameterHandler &prm);
  void parse(ParameterHandler &prm);
};

struct OutputParameters
{
  bool write_vtu = true;
  bool mechanism_picture = true;
  bool verbose = false;  ///< residual norms per Newton iteration

  static void declare(ParameterHandler &prm);
  void parse(ParameterHandler &prm);
};

struct Scene
{
  std::string file;       ///< the parameter file, as given
  std::string directory;  ///< its folder: relative paths are looked up there, then in the repository
  unsigned int dimension = 2;
  unsigned int element_degree = 2;
  GeometryParameters geometry;
  MaterialParameters materials;
  BoundaryParameters boundaries;
  PorePressureParameters pore_pressure;
  ErosionParameters erosion;
  GravityParameters gravity;
  StrengthReductionParameters strength_reduction;
  LimitPointParameters limit_point;
  SolverParameters solver;
  OutputParameters output;

  static void declare(ParameterHandler &prm);
  /// Reads and checks a scene file. Throws SceneError naming the file and the entry.
  static Scene read(const std::string &path);
};

/// Resolves a path named in a scene: absolute, relative to the scene's folder, or relative to the
/// repository root; throws SceneError naming the entry when no such file exists.
std::string resolve_scene_path(const std::string &value, const std::string &scene_directory,
                               const std::string &scene_file, const std::string &entry);
}  // namespace suffusion::fe
