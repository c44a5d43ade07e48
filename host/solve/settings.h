// Solver settings: method, backend, form factors, visibility, convergence.
#pragma once

#include <cstddef>
#include <functional>
#include <glm/vec3.hpp>
#include <string>
#include <vector>

#include "formfactor/element_formfactor.h"
#include "mesh/mesh.h"
#include "visibility/visibility.h"

namespace radiosity {

enum class Method { jacobi, gauss_seidel, progressive, direct, hierarchical };
enum class Backend { cpu, opencl };
// Clusters above the input polygons (hierarchical radiosity on the CPU): always, never, or
// where the roots are at least kClusterMinRoots.
enum class Clustering { automatic, on, off };

const char* to_string(Method method);
bool parse_method(const std::string& name, Method* method);
const char* to_string(Backend backend);
bool parse_backend(const std::string& name, Backend* backend);
const char* to_string(Clustering clustering);
bool parse_clustering(const std::string& name, Clustering* clustering);

// Convergence: stop when the unconverged power (residual or unshot) falls below this fraction
// of the emitted power.
constexpr double kDefaultTolerance = 1e-4;
// Iteration caps when the user gives none, at least: sweeps for Jacobi and Gauss-Seidel, shots
// per element for progressive refinement (default_iteration_cap raises them for bright scenes).
constexpr int kDefaultMaxSweeps = 1000;
constexpr int kDefaultMaxShotsPerElement = 100;
// The most a default cap is raised: a scene of reflectance 1 may have no finite solution.
constexpr int kMaxDefaultCapFactor = 100;
// The direct dense solve is O(n^3): a check for small scenes, refused above this size.
constexpr int kMaxDirectElements = 6000;

// Hierarchical radiosity (HSA91). The thresholds are scale-free: they keep their meaning when a
// scene's units or light are scaled, so the thesis's values (depth 9, eps 0.0003 and minimum
// area 0.0002 in its unit box, whose light is not given) become fractions of the scene's own
// power and area.
// A link is refined while the power it carries, B_s F A_r, exceeds this fraction of the scene's
// radiated power sum(A B) at the iteration's start (both summed over the channels): the same
// relative accuracy in a dim open scene and in a bright closed room, whose radiated power is
// 1 / (1 - rho) times the emitted (a fraction of the emitted power refined a room of
// reflectance 0.99 a hundred times deeper than one of 0.5 for the same relative error).
// 3e-5 reaches a median tile error of 1.1% and a p90 of 4.4% on the Cornell box against a path
// tracer; smaller values keep improving it (docs/RESULTS.md).
constexpr double kDefaultRefineEpsilon = 3e-5;
// Partly occluded links are refined down to this fraction of the refine epsilon (thesis Alg. 6:
// BFA_EPSILON below BFA_MAX): shadow edges get finer elements than smooth light, yet links that
// carry next to nothing are not refined for their shadows. 0 (--shadow-eps 0) refines every
// partly occluded link down to the limits (min area, max depth).
constexpr double kShadowEpsilonFraction = 1.0 / 16.0;
// Rays for the visibility of a faint link (hr_faint_link) in a clustered solve, instead of
// visibility_rays: 428,155 of WusonOBJ's 682,577 links end faint, and their rays were most of its
// solve. An error of 1/4 in such a link's V moves its receiver's B by about 1/256 of the
// scene's mean radiosity (docs/RESULTS.md: against all 16 rays and against the solve without
// clusters).
constexpr int kDefaultFaintRays = 4;
// No element is made smaller than this fraction of the scene's total area.
constexpr double kDefaultMinAreaFraction = 1e-5;
// Levels below a root polygon (the thesis's 9: up to 4^9 leaves per root).
constexpr int kDefaultMaxDepth = 9;
// The deepest --max-depth accepted: 4^15 leaves per root are far beyond any memory.
constexpr int kMaxDepthLimit = 15;
// Iterations (refine, gather, push/pull) when the user gives no cap.
constexpr int kDefaultMaxHierarchicalIterations = 100;
constexpr int kDefaultReplacementGroupsPerUnit = 8;
// Iterations, after the links last changed, in which the hierarchy's column scales step towards
// balance (shared/hierarchical_link.h, hr_column_step); then they stay, and the solve converges
// as a fixed system. Balancing on and on converged slowly where the links are few (the thesis
// box at eps 1e-2: 111 iterations to 1e-6, 15 with 8 steps), and balancing longer does not bring
// the closed rooms nearer their exact totals.
constexpr int kColumnBalanceIterations = 8;
// A refinement that adds at most this fraction of the links leaves the column balance as it
// is. Late in a solve the oracle keeps adding a trickle of links whose power crossed eps as B
// settled (the office: 10 to 40 of 6.1 million an iteration); restarting the balance for each
// kept it stepping, and its steps alone held the residual just above the tolerance for 30
// iterations.
constexpr double kColumnBalanceTrickle = 1e-3;

// Whether an iteration that added `links_added` links, leaving `links`, restarts the column
// balance (kColumnBalanceIterations).
inline bool restarts_column_balance(long long links_added, long long links) {
  return links_added > kColumnBalanceTrickle * static_cast<double>(links);
}
// Roots from which --clustering auto clusters them: below, linking every pair of roots costs
// less than the tree (the Cornell box's 36 roots link in microseconds) and gives each pair its
// analytic form factor.
constexpr int kClusterMinRoots = 512;

// The cap on iterations (sweeps, hierarchical iterations, shots per element) when the user gives
// none: `base`, raised to twice the iterations that an unaccelerated sweep, which removes the
// fraction 1 - rho of the error, takes to reach `tolerance` at the scene's largest reflectance
// (ln(1 / tolerance) / (1 - rho): 1,842 at rho 0.99, tolerance 1e-4), and at most
// kMaxDefaultCapFactor times `base`. A solve that reaches a cap is reported as not converged.
int default_iteration_cap(int base, double max_reflectance, double tolerance);
// The largest reflectance of any element and channel.
double max_reflectance(const std::vector<glm::dvec3>& reflectance);

struct HierarchicalSettings {
  double eps = kDefaultRefineEpsilon;          // fraction of the radiated power
  double min_area = kDefaultMinAreaFraction;   // fraction of the total area
  double shadow_eps = kShadowEpsilonFraction;  // fraction of eps for partly occluded links
  int max_depth = kDefaultMaxDepth;
  Clustering clustering = Clustering::automatic;
  int faint_rays = kDefaultFaintRays;  // at most visibility_rays are cast
  int links_of = -1;  // a leaf (index in the elements file) whose links the result lists
  // Nodes and links the OpenCL solver's arrays hold before they first grow (0: its default).
  size_t device_nodes = 0, device_links = 0;
  // The OpenCL solver's round reads: of a copy of the counts, on a queue of its own, instead of
  // on the work queue (a launch more per read; off by default, docs/RESULTS.md says why).
  bool device_read_queue = false;
  // The OpenCL solver's replacements per work-group (kernels/hierarchy_links.cl, replace_links):
  // 16, doubled up to 256 while the round's groups still number this many per compute unit, so
  // that large rounds take their form factors with every work-item (0: 16 always).
  int device_replacement_groups_per_unit = kDefaultReplacementGroupsPerUnit;
};

struct SolveSettings {
  Method method = Method::jacobi;
  Backend backend = Backend::cpu;
  std::string device;  // OpenCL device: index or name part; empty: RADIOSITY_DEVICE or default
  FormFactorSettings form_factor;
  int visibility_rays = kDefaultVisibilityRays;  // 0: no occlusion test
  HierarchicalSettings hierarchical;
  double tolerance = kDefaultTolerance;
  int max_iterations = 0;  // 0: the method's default cap
  int threads = 0;         // 0: every hardware thread
  // Leave out what the scene does not call for, each time for the same answer (the report's
  // `skipped`): false computes everything, the reference that the skips are tested against.
  bool skip_unneeded_effects = true;
  // Called now and then with a one-line status ("sweep 12, residual 3.1e-04").
  std::function<void(const std::string&)> progress;
  // The same steps as numbers, where set: the count (an iteration) and the measure (a residual).
  std::function<void(long long count, double measure)> progress_step;
  // Called after every iteration (a sweep, a shot, a hierarchical iteration) with the elements
  // (a hierarchy's leaves so far) and their B, in the scene's units, where set
  // (--image-every-iteration); on OpenCL each call reads B (and the tree) from the device.
  std::function<void(const Mesh& elements, const std::vector<glm::dvec3>& radiosity)> on_iteration;
};

// The cap on sweeps or hierarchical iterations: --max-iterations when given, else
// default_iteration_cap of `base` at the scene's largest reflectance and the tolerance.
int iteration_cap(const SolveSettings& settings, int base, double max_reflectance);

}  // namespace radiosity
