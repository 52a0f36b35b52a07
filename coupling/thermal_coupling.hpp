#pragma once
// Heat and DEM joined by operator splitting (docs/case-files.md, [thermal]; physics.md section 8).
//
// Bodies: one temperature per rigid body: every free sphere (ordered by persistent id) and every clump
// (after them, in body order). Mass m_i from the DEM; area A_i = sum of the member spheres' 4 pi r^2
// (for a clump this counts the buried caps too: an overestimate of its convecting surface).
//
// One coupling interval [t0, t1] of a DEM phase (Lie splitting, first order in the interval):
//   1. the DEM advances n whole steps from t0 to t1 with the contact coefficients of T(t0);
//   2. the contact view at t1 is handed to the heat model: sphere pairs in contact with
//      a = sqrt(R_eff xi) (R_eff = r_i r_j / (r_i + r_j)), sphere-wall contacts with a = sqrt(r xi),
//      sphere positions for the laser;
//   3. the integrator advances T over [t0, t1] with that frozen view (CVODE with error control, or
//      forward Euler with a fixed step);
//   4. temperature-dependent properties (Y, nu, mu, restitution tables) are evaluated at T(t1) and fed
//      back to the DEM's contact coefficients (dem::Simulation::set_sphere_materials).
// A frozen phase (DEM off) hands the view over once and integrates heat only; the DEM clock stops and
// the coupling's clock time() goes on. CVODE's history carries over between intervals whenever the
// model is unchanged (frozen phases), and restarts cleanly when the contacts were handed over again.
//
// Checkpoints (save_state / load_state, written by cases/run.cpp with the DEM state): taken only at an
// interval end, they hold the temperatures, the clock, where run() is (phase, DEM steps done in it, the
// end time of a frozen phase), the coupling interval of every phase begun, the energy bookkeeping,
// the integrator's counters and forward Euler's step, and the per-sphere properties last fed back to
// the DEM (a frozen phase changes T without feeding back, so they are stored, not recomputed). CVODE's
// BDF history (order, step sizes, Nordsieck array) is not stored: instead save_state ends the current
// CVODE integration, so the next interval starts CVODE afresh from the current T, exactly as a coupling
// restored from the checkpoint does. A run that writes checkpoints therefore restarts CVODE at every
// checkpoint time (within the tolerances of a run without them; nothing changes in a DEM phase, where
// each interval restarts CVODE anyway) and a resumed run reproduces it bit for bit.
//
// Energy bookkeeping per interval: stored = sum_i m_i h(T_i) - same at the start; in = laser + sources
// (Simpson on t0, mid, t1; the laser's power is smooth in t); out = -(boundary power), the boundary power
// sum_i C_i dT_i/dt - in (walls, convection, radiation; internal conduction cancels) by the trapezoid
// rule on t0 and t1. in - out - stored is the quadrature's residual.
#include <chrono>
#include <cstdint>
#include <functional>
#include <limits>
#include <iosfwd>
#include <memory>
#include <vector>

#include "coupling/thermal_spec.hpp"
#include "dem/simulation.hpp"
#include "thermal/heat_model.hpp"
#include "thermal/integrator.hpp"

namespace coupling {

struct EnergyBalance {
  double in = 0.0;      ///< J, laser + sources
  double laser = 0.0;   ///< J, absorbed laser energy
  double out = 0.0;     ///< J, net loss through walls, convection, radiation
  double stored = 0.0;  ///< J, change of sum m h(T)
};

class ThermalCoupling {
 public:
  /// sim must be set up (dem::Simulation::setup called); it must outlive the coupling.
  ThermalCoupling(ThermalSpec spec, dem::Simulation& sim);
  ~ThermalCoupling();
  ThermalCoupling(const ThermalCoupling&) = delete;
  ThermalCoupling& operator=(const ThermalCoupling&) = delete;

  /// Runs the phases, from where the last call (or the state restored by load_state) stopped: a second
  /// call after all phases returns at once. after_step runs after each DEM step, after_interval after
  /// each interval. Intervals also end at the multiples of sync_interval (s, 0: none), for outputs (a DEM
  /// phase at the first step at or after it), and at break_at (s): a run that stops there and one
  /// that goes on then share their intervals, so a checkpoint taken there resumes exactly.
  void run(const std::function<void()>& after_step, const std::function<void()>& after_interval,
           double sync_interval = 0.0, double break_at = std::numeric_limits<double>::infinity());
  /// One interval of a DEM phase: `steps` DEM steps, then heat over them (steps 1-4 above).
  void advance_dem(std::int64_t steps, const std::function<void()>& after_step = {});
  /// Heat only, on the frozen bed, from time() to t1.
  void advance_frozen(double t1);
  /// Hands the current DEM contacts to the heat model (done by advance_dem; call it before
  /// advance_frozen if the DEM moved since the last hand-over).
  void hand_over_contacts();

  /// The default interval of a phase: DEM phases 0.1 tau (whole DEM steps, at least one), frozen
  /// phases duration / 100 (ThermalSpec::interval_fraction, frozen_intervals).
  [[nodiscard]] double default_interval(const Phase& phase) const;
  /// tau = HeatModel::euler_step_limit at the current T and contacts, s.
  [[nodiscard]] double thermal_time_scale() const;

  /// Checkpoint of the coupling (see the header comment); call it at an interval end only (from
  /// run's after_interval or between advance_* calls). It also ends the current CVODE integration.
  void save_state(std::ostream& out);
  /// Restores a state written by save_state. The coupling must be made for the same case, on the DEM
  /// state restored from the same checkpoint. Throws std::runtime_error saying what does not match.
  void load_state(std::istream& in);

  /// Replaces the body temperatures (K, one per body) and restarts the energy bookkeeping there.
  void set_temperatures(std::vector<double> temperature);

  [[nodiscard]] double time() const { return t_; }
  [[nodiscard]] const std::vector<double>& temperatures() const { return temp_; }  ///< per body, K
  [[nodiscard]] std::vector<double> sphere_temperatures() const;  ///< per sphere, current order, K
  [[nodiscard]] const thermal::HeatModel& model() const { return *model_; }
  [[nodiscard]] thermal::IntegratorStats stats() const;
  [[nodiscard]] const EnergyBalance& energy() const { return energy_; }
  [[nodiscard]] double energy_content() const { return model_->energy(temp_); }  ///< sum m h(T), J
  [[nodiscard]] std::int64_t intervals() const { return intervals_; }
  [[nodiscard]] double integrate_seconds() const { return integrate_s_; }  ///< wall time in the integrator
  [[nodiscard]] double hand_over_seconds() const { return hand_over_s_; }  ///< wall time building views
  [[nodiscard]] const ThermalSpec& spec() const { return spec_; }
  [[nodiscard]] std::size_t body_count() const { return temp_.size(); }
  /// Coupling interval used by each phase so far (s).
  [[nodiscard]] const std::vector<double>& phase_intervals() const { return phase_intervals_; }
  /// The fixed step forward Euler uses (0 with CVODE).
  [[nodiscard]] double euler_step() const { return euler_dt_; }

 private:
  void map_spheres();
  void update_properties();
  void integrate(double t1);
  double boundary_power(double t);
  double laser_energy(double t0, double t1);
  void make_integrator();

  ThermalSpec spec_;
  dem::Simulation& sim_;
  std::unique_ptr<thermal::HeatModel> model_;
  std::unique_ptr<thermal::Integrator> integrator_;
  thermal::IntegratorStats retired_;  // stats of integrators replaced at phase changes
  std::vector<double> temp_;
  std::vector<std::int64_t> free_ids_;  // sorted ids of free spheres: body index = position
  std::size_t n_free_ = 0;
  std::vector<int> sphere_body_;        // per sphere (current order)
  std::int64_t mapped_at_rebuild_ = -1;
  std::vector<double> source_watts_;    // per body (empty: none)
  double t_ = 0.0;
  double euler_dt_ = 0.0;
  double e0_ = 0.0;
  EnergyBalance energy_;
  std::int64_t intervals_ = 0;
  double integrate_s_ = 0.0, hand_over_s_ = 0.0;
  std::vector<double> phase_intervals_;
  // Where run() is: the current phase, whether its start (interval, integrator) is done, the DEM steps
  // done in a DEM phase, the coupling time at which a frozen phase ends.
  std::size_t phase_ = 0;
  bool phase_started_ = false;
  std::int64_t phase_steps_done_ = 0;
  double phase_end_ = 0.0;
  std::vector<double> scratch_, per_body_;
  // View arrays (the model copies them during set_contacts / set_spheres).
  std::vector<int> ci_, cj_, wb_, wid_;
  std::vector<double> ca_, wa_, sx_, sy_, sz_, sr_;
};

}  // namespace coupling
