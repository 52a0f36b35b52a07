// The DEM system and its time step (docs/architecture.md, "one time step").
//
// Velocity Verlet: half kick and drift of every free sphere; neighbor list
// rebuilt when a sphere has moved more than half the skin (contact history
// remapped by persistent ids); contact forces per pair and per wall
// candidate, each written once into a slab aligned with its list; a gather
// per sphere in a fixed order (so results do not depend on the thread count)
// fused with the second half kick.
#pragma once

#include <cstdint>
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

#include "dem/contact_law.hpp"
#include "dem/material.hpp"
#include "dem/neighbor_list.hpp"
#include "dem/particles.hpp"
#include "dem/plane_wall.hpp"
#include "dem/rigid_bodies.hpp"
#include "dem/mesh/mesh_wall.hpp"

namespace dem {

struct SimulationSettings {
  double dt = 1e-7;                 // s
  Vec3 gravity{0.0, 0.0, -9.81};    // m/s^2
  double skin = 0.0;                // m; 0 picks half the smallest radius
  std::string tangential = "history";  // "history" or "none"
  double max_overlap_ratio = 0.1;   // stop when xi / r_min exceeds this
  int sort_every = 50;              // re-sort spheres for locality every N rebuilds (0: never)
  bool near_list = true;            // skip pairs known to be apart (same forces; false: visit every pair)
  double dt_bound = 0.0;            // the stability bound, reported in guard messages
};

// A triangle-mesh wall in the simulation: geometry, grid and motion
// (dem/mesh/mesh_wall.hpp) with its name and material.
struct MeshWallEntry {
  std::string name;
  int material = 0;
  mesh::MeshWall wall;
};

// Total force and torque the spheres exert on a wall; torque about the wall's
// reference point (plane: its point; mesh: its body-frame origin).
struct WallLoad {
  Vec3 force, torque, reference;
};

struct TimeStepBounds {
  double rayleigh = 0.0;      // min over spheres, s
  double hertz = 0.0;         // min elastic contact time at the expected speed, s
  double expected_speed = 0.0;
  double min() const { return std::min(rayleigh, hertz); }
};

class Simulation {
 public:
  Simulation(std::vector<Material> materials, PairTable pairs, SimulationSettings settings);

  Particles& particles() { return p_; }
  const Particles& particles() const { return p_; }
  std::vector<PlaneWall>& walls() { return walls_; }
  std::vector<MeshWallEntry>& mesh_walls() { return meshes_; }
  const std::vector<MeshWallEntry>& mesh_walls() const { return meshes_; }
  RigidBodies& bodies() { return bodies_; }
  const RigidBodies& bodies() const { return bodies_; }
  const std::vector<PlaneWall>& walls() const { return walls_; }
  const std::vector<Material>& materials() const { return materials_; }
  const PairTable& pair_table() const { return pairs_; }
  const SimulationSettings& settings() const { return settings_; }

  // Builds lists and evaluates the initial forces; call once before step().
  void setup();

  // The whole dynamic state (spheres, bodies, contact histories, last forces,
  // the positions of the last neighbor build, time, counters), binary. A
  // Simulation built from the same case and then load_state()d continues
  // exactly as the saved one would have (bitwise, at the same thread count).
  // load_state replaces setup().
  void save_state(std::ostream& out) const;
  void load_state(std::istream& in);
  void step();
  void run(std::int64_t steps, const std::function<void()>& after_step = {});

  double time() const { return time_; }
  std::int64_t step_count() const { return step_; }
  std::int64_t rebuild_count() const { return rebuilds_; }
  std::int64_t near_build_count() const { return near_builds_; }
  // Entries in the current near list (the pairs the force loop visits).
  std::size_t near_size() const;
  double max_overlap_ratio() const { return max_overlap_ratio_; }  // of the last evaluation
  double peak_overlap_ratio() const { return peak_overlap_ratio_; }  // over the run

  double kinetic_energy() const;  // translational + rotational, J
  std::size_t contact_count() const;  // sphere pairs with xi > 0
  double coordination_number() const { return p_.size() ? 2.0 * contact_count() / p_.size() : 0.0; }
  // Force exerted by the spheres on each plane wall in the last evaluation.
  std::vector<Vec3> wall_forces() const;
  // Loads on every wall: plane walls first, then mesh walls.
  std::vector<WallLoad> wall_loads() const;
  // Force the spheres exert on each triangle of mesh wall k.
  std::vector<Vec3> mesh_triangle_forces(std::size_t k) const;
  // Largest number of contacts one sphere may have with one mesh.
  static constexpr int kMaxMeshContacts = 6;
  const NeighborList& neighbors() const { return nl_; }
  std::size_t memory_bytes() const;

  // Contacts of the last evaluation, for tests and the thermal coupling.
  struct Contact { int i, j; double xi; Vec3 f_on_i; };
  std::vector<Contact> contacts() const;
  // Sphere-wall contacts of the last evaluation: wall indexes the plane walls
  // first, then the mesh walls (walls().size() + mesh index); one entry per
  // touching face of a mesh.
  struct WallContact { int i, wall; double xi; };
  std::vector<WallContact> wall_contacts() const;

  // Per-sphere effective properties that replace the sphere's material in the
  // contact coefficients (temperature-dependent properties, set by the
  // coupling between steps). Pairs combine them as PairTable does (Y*, G*,
  // k_t = 8 G*, mean friction) and by the mean of the spheres' beta; the wall
  // side keeps its material, A_t its pair value. Allocated only when set; the
  // force loops never read them: the coefficient slabs are recomputed here and
  // at every neighbor-list build.
  struct SphereMaterial {
    double youngs_modulus = 0.0;  // Pa
    double poisson_ratio = 0.0;   // 1
    double friction = 0.0;        // mu
    double beta = 0.0;            // s^(1/5) m^(-1/5), see material.hpp
  };
  // One entry per sphere in the current index order (kept aligned through
  // re-sorts); empty restores the materials' coefficients.
  void set_sphere_materials(std::vector<SphereMaterial> m);
  const std::vector<SphereMaterial>& sphere_materials() const { return sphere_mat_; }

  static TimeStepBounds time_step_bounds(const Particles& p, const std::vector<Material>& materials,
                                         const PairTable& pairs, const std::vector<PlaneWall>& walls,
                                         double expected_speed);

 private:
  template <class Tangential> void compute_forces();
  template <class Tangential> void gather_and_kick(bool kick);
  void half_kick_and_drift();
  bool needs_rebuild() const;
  void rebuild();
  void sort_for_locality();
  void refresh_coefficients();  // from sphere_mat_
  void check_guards();
  [[noreturn]] void fail_non_finite();

  std::vector<Material> materials_;
  PairTable pairs_;
  SimulationSettings settings_;
  Particles p_;
  std::vector<PlaneWall> walls_;
  std::vector<MeshWallEntry> meshes_;
  RigidBodies bodies_;

  NeighborList nl_;
  std::vector<ContactCoefficients> pair_coef_;
  // What a pair entry keeps from step to step, in one 32-byte record: the
  // tangential history s and the overlap xi (<= 0 when apart). The force loop
  // streams this and the coefficients for every list entry, so the record is
  // kept small; the pair's force is in its reverse share (-f).
  struct alignas(32) PairState {
    Vec3 s;
    double xi = 0.0;
  };
  std::vector<PairState> pair_state_;
  // The other side's share of each pair, written by the force loop into the
  // reverse list's order (slot of entry p: pair_rev_slot_[p]) so the gather
  // reads it sequentially: force -f and torque (r_j - xi/2) n x F_t.
  struct PairReverse { Vec3 f, t; };
  std::vector<PairReverse> pair_rev_;
  std::vector<int> pair_rev_slot_;
  // Wall candidates: CSR by sphere.
  std::vector<int> wall_start_, wall_id_;
  std::vector<ContactCoefficients> wall_coef_;
  std::vector<Vec3> wall_hist_;
  std::vector<PairForce> wall_out_;

  // Mesh candidates: CSR by sphere, each with the contacts of the last step
  // (to carry the tangential spring across triangle edges).
  struct MeshCandidate {
    int mesh = 0;
    int n = 0;
    mesh::MeshContact c[kMaxMeshContacts];
    Vec3 s[kMaxMeshContacts];
    Vec3 f[kMaxMeshContacts];  // force on the sphere
  };
  struct MeshOut { Vec3 f, t; };
  std::vector<int> mesh_start_;
  std::vector<MeshCandidate> mesh_cand_;
  // Triangles within r + skin of each candidate at the last build (body frame
  // of the mesh): the Verlet list of the mesh, CSR by candidate.
  std::vector<int> mesh_tri_start_;
  std::vector<std::uint32_t> mesh_tri_;
  std::vector<ContactCoefficients> mesh_coef_;
  std::vector<MeshOut> mesh_out_;
  std::vector<mesh::Pose> mesh_pose_at_build_;
  std::vector<char> mesh_static_;  // no motion, identity pose: skip the frame changes
  template <class Tangential> double compute_mesh_forces();
  void rebuild_mesh_candidates();
  std::vector<std::int64_t> old_ids_;  // ids before the last re-sort

  std::vector<SphereMaterial> sphere_mat_;  // empty unless set_sphere_materials

  std::vector<Vec3> x_at_build_;
  double time_at_build_ = 0.0;
  // The near list: the entries of the neighbor list whose gap was below
  // near_skin_ when it was built, per sphere from nl_.start[i] to near_end_[i].
  // Valid while no sphere has moved near_skin_/2 since (x_at_near_); every
  // other entry is apart until then, so the force loop skips it and the
  // forces are bitwise the same as over the whole list. near_skin_ adapts to
  // how long the lists last (docs/architecture.md).
  struct NearEntry { int p, j; };
  std::vector<NearEntry> near_;
  std::vector<int> near_end_;
  std::vector<int> near_rev_end_;       // per sphere: end of its near reverse shares
  std::vector<std::uint8_t> near_keep_;  // per entry: in the near list
  std::vector<Vec3> x_at_near_;
  double near_skin_ = 0.0;
  std::int64_t near_step_ = 0;  // the step it was built at
  std::int64_t near_builds_ = 0;
  bool near_moved_ = false;
  void build_near(bool expired);  // expired: the last one ran out (else a full rebuild)
  bool restoring_ = false;  // load_state: rebuild without re-sorting
  std::vector<Vec3> wall_point_at_build_;
  bool history_ = true;
  void (Simulation::*forces_)() = nullptr;
  void (Simulation::*gather_)(bool) = nullptr;

  double time_ = 0.0;
  std::int64_t step_ = 0;
  std::int64_t rebuilds_ = 0;
  double max_overlap_ratio_ = 0.0;
  double peak_overlap_ratio_ = 0.0;
  bool non_finite_ = false;
  bool moved_ = false;  // a sphere moved more than skin/2 since the last build
};

}  // namespace dem
