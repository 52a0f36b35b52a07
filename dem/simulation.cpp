#include "dem/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "dem/errors.hpp"

#include <omp.h>

namespace dem {

namespace {

// The registry of composed laws: the run-time choice is made here, once.
struct LawEntry {
  const char* name;
  bool history;
};
constexpr LawEntry kLaws[] = {{"history", true}, {"none", false}};

// Deterministic sum: fixed-size chunks summed in order, whatever the threads.
template <class F>
double chunked_sum(std::size_t n, F&& term) {
  constexpr std::size_t chunk = 4096;
  const std::size_t nc = (n + chunk - 1) / chunk;
  std::vector<double> part(nc, 0.0);
#pragma omp parallel for schedule(static)
  for (std::size_t c = 0; c < nc; ++c) {
    double s = 0.0;
    const std::size_t e = std::min(n, (c + 1) * chunk);
    for (std::size_t i = c * chunk; i < e; ++i) s += term(i);
    part[c] = s;
  }
  return std::accumulate(part.begin(), part.end(), 0.0);
}

// The staging area of the batched pair loop (compute_forces): one per thread.
struct PairBatch {
  static constexpr int kSize = 64;
  static constexpr int kLanes = 8;  // doubles per AVX-512 vector; kSize is a multiple
  alignas(64) double dx[kSize], dy[kSize], dz[kSize], d2[kSize], sum_r[kSize], ri[kSize], rj[kSize];
  alignas(64) double dvx[kSize], dvy[kSize], dvz[kSize], wix[kSize], wiy[kSize], wiz[kSize];
  alignas(64) double wjx[kSize], wjy[kSize], wjz[kSize];
  alignas(64) double rho[kSize], c_n[kSize], kt_r[kSize], at_r[kSize], mu[kSize];
  alignas(64) double sx[kSize], sy[kSize], sz[kSize];
  alignas(64) double fx[kSize], fy[kSize], fz[kSize], gx[kSize], gy[kSize], gz[kSize], xi[kSize], la[kSize], laj[kSize];
  int pair[kSize], home[kSize];
};

// The contact law over a staged batch: one vectorised loop (structure of
// arrays in, structure of arrays out). Returns the largest overlap ratio.
template <class Tangential>
__attribute__((noinline)) double batch_contacts(PairBatch& b, int m, double dt) {
  if (m == 0) return 0.0;
  // Pad to whole vectors with copies of the last entry (results unused), so
  // every contact goes through the same vector code whatever its slot: a
  // remainder loop may contract a*b+c differently, and a contact's slot
  // depends on the thread partition, which must not change the forces.
  const int padded = (m + PairBatch::kLanes - 1) / PairBatch::kLanes * PairBatch::kLanes;
  for (int k = m; k < padded; ++k)
    for (double* a : {b.dx, b.dy, b.dz, b.d2, b.sum_r, b.ri, b.rj, b.dvx, b.dvy, b.dvz, b.wix, b.wiy, b.wiz,
                      b.wjx, b.wjy, b.wjz, b.rho, b.c_n, b.kt_r, b.at_r, b.mu, b.sx, b.sy, b.sz})
      a[k] = a[m - 1];
  double mr = 0.0;
#pragma omp simd reduction(max : mr) simdlen(PairBatch::kLanes)
  for (int k = 0; k < padded; ++k) {
    const double dist = std::sqrt(b.d2[k]);
    const double inv = 1.0 / dist;
    const Vec3 nrm{b.dx[k] * inv, b.dy[k] * inv, b.dz[k] * inv};
    const double xi = b.sum_r[k] - dist;
    const double la_i = b.ri[k] - 0.5 * xi, la_j = b.rj[k] - 0.5 * xi;
    const Vec3 wsum{la_i * b.wix[k] + la_j * b.wjx[k], la_i * b.wiy[k] + la_j * b.wjy[k],
                    la_i * b.wiz[k] + la_j * b.wjz[k]};
    const Vec3 v_rel = Vec3{b.dvx[k], b.dvy[k], b.dvz[k]} + cross(wsum, nrm);
    const ContactCoefficients cf{b.rho[k], b.c_n[k], b.kt_r[k], b.at_r[k], b.mu[k]};
    Vec3 sh{b.sx[k], b.sy[k], b.sz[k]};
    const PairForce pf = contact_force<Tangential>(nrm, xi, v_rel, dt, cf, sh);
    b.fx[k] = pf.f.x; b.fy[k] = pf.f.y; b.fz[k] = pf.f.z;
    b.gx[k] = pf.g.x; b.gy[k] = pf.g.y; b.gz[k] = pf.g.z;
    b.xi[k] = xi;
    b.la[k] = la_i;
    b.laj[k] = la_j;
    b.sx[k] = sh.x; b.sy[k] = sh.y; b.sz[k] = sh.z;
    mr = std::max(mr, xi / std::min(b.ri[k], b.rj[k]));
  }
  return mr;
}

}  // namespace

Simulation::Simulation(std::vector<Material> materials, PairTable pairs, SimulationSettings settings)
    : materials_(std::move(materials)), pairs_(std::move(pairs)), settings_(std::move(settings)) {
  const LawEntry* law = nullptr;
  for (const auto& e : kLaws)
    if (settings_.tangential == e.name) law = &e;
  if (!law) throw std::invalid_argument("unknown tangential model '" + settings_.tangential + "'");
  history_ = law->history;
  if (history_) {
    forces_ = &Simulation::compute_forces<TangentialHistory>;
    gather_ = &Simulation::gather_and_kick<TangentialHistory>;
  } else {
    forces_ = &Simulation::compute_forces<TangentialNone>;
    gather_ = &Simulation::gather_and_kick<TangentialNone>;
  }
}

void Simulation::setup() {
  if (settings_.skin <= 0.0) {
    double r_min = std::numeric_limits<double>::max();
    for (double r : p_.radius) r_min = std::min(r_min, r);
    settings_.skin = p_.size() ? 0.5 * r_min : 0.0;
  }
  double r_max = 0.0;
  for (double r : p_.radius) r_max = std::max(r_max, r);
  for (const auto& m : meshes_)
    if (m.wall.grid().margin() < r_max + settings_.skin)
      throw std::invalid_argument("mesh wall '" + m.name + "': its grid margin " + std::to_string(m.wall.grid().margin()) +
                                  " m must be at least the largest radius plus the skin, " +
                                  std::to_string(r_max + settings_.skin) + " m (build the MeshWall with that margin)");
  rebuild();
  (this->*forces_)();
  (this->*gather_)(false);
  if (!bodies_.empty()) bodies_.gather_and_kick(p_, settings_.gravity, settings_.dt, false);
  check_guards();
}

void Simulation::half_kick_and_drift() {
  const double dt = settings_.dt, h = 0.5 * dt;
  const double lim2 = 0.25 * settings_.skin * settings_.skin;
  const int n = static_cast<int>(p_.size());
  Vec3* x = p_.x.data();
  Vec3* v = p_.v.data();
  Vec3* w = p_.omega.data();
  const Vec3* f = p_.f.data();
  const Vec3* t = p_.torque.data();
  const Vec3* x0 = x_at_build_.data();
  const Vec3* xn = x_at_near_.data();
  const double lim2_near = 0.25 * near_skin_ * near_skin_;
  const double* inv_mass = p_.inv_mass.data();
  const double* inv_inertia = p_.inv_inertia.data();
  const int* body = p_.body.data();
  bool bad = false, moved = false, near_moved = false;
#pragma omp parallel for schedule(static) reduction(|| : bad, moved, near_moved)
  for (int i = 0; i < n; ++i) {
    if (body[i] < 0) {
      v[i] += (h * inv_mass[i]) * f[i];
      w[i] += (h * inv_inertia[i]) * t[i];
      x[i] += dt * v[i];
    }
    const double d2 = norm2(x[i] - x0[i]);
    bad = bad || !std::isfinite(d2);
    moved = moved || d2 > lim2;
    near_moved = near_moved || norm2(x[i] - xn[i]) > lim2_near;
  }
  if (bad) non_finite_ = true;
  moved_ = moved;
  near_moved_ = near_moved;
}

bool Simulation::needs_rebuild() const {
  if (moved_) return true;
  const double lim2 = 0.25 * settings_.skin * settings_.skin;
  for (std::size_t w = 0; w < walls_.size(); ++w)
    if (norm2(walls_[w].point_at(time_) - wall_point_at_build_[w]) > lim2) return true;
  // A rigid motion's displacement is affine in the point: its largest value
  // over the mesh's bounding box is at a corner.
  for (std::size_t k = 0; k < meshes_.size(); ++k) {
    const auto& mw = meshes_[k].wall;
    if (mw.motion().is_static()) continue;
    const mesh::Pose now = mw.motion().pose(time_);
    const mesh::Pose& then = mesh_pose_at_build_[k];
    Vec3 lo{1e300, 1e300, 1e300}, hi = -lo;
    for (const Vec3& q : mw.mesh().vertices())
      for (int d = 0; d < 3; ++d) { lo[d] = std::min(lo[d], q[d]); hi[d] = std::max(hi[d], q[d]); }
    for (int corner = 0; corner < 8; ++corner) {
      const Vec3 q{corner & 1 ? hi.x : lo.x, corner & 2 ? hi.y : lo.y, corner & 4 ? hi.z : lo.z};
      if (norm2(now.to_world(q) - then.to_world(q)) > lim2) return true;
    }
  }
  return false;
}

void Simulation::step() {
  if (non_finite_) fail_non_finite();
  if (!bodies_.empty()) bodies_.half_kick_and_drift(p_, settings_.dt);
  half_kick_and_drift();
  time_ += settings_.dt;
  ++step_;
  if (non_finite_) fail_non_finite();
  if (needs_rebuild()) rebuild();
  else if (near_moved_) build_near(true);
  (this->*forces_)();
  (this->*gather_)(true);
  if (!bodies_.empty()) bodies_.gather_and_kick(p_, settings_.gravity, settings_.dt, true);
  check_guards();
}

void Simulation::run(std::int64_t steps, const std::function<void()>& after_step) {
  for (std::int64_t s = 0; s < steps; ++s) {
    step();
    if (after_step) after_step();
  }
}

template <class Tangential>
void Simulation::compute_forces() {
  constexpr bool kHist = Tangential::history_size > 0;
  const double dt = settings_.dt;
  const int n = static_cast<int>(p_.size());
  const Vec3* x = p_.x.data();
  const Vec3* v = p_.v.data();
  const Vec3* w = p_.omega.data();
  const double* r = p_.radius.data();
  Vec3* f_home = p_.f.data();       // the home side's sum; the gather adds the rest
  Vec3* t_home = p_.torque.data();
  const int* start = nl_.start.data();
  const int* near_end = near_end_.data();
  const NearEntry* near = near_.data();
  const ContactCoefficients* coef = pair_coef_.data();
  PairState* state = pair_state_.data();
  PairReverse* rev = pair_rev_.data();
  const int* slot = pair_rev_slot_.data();
  const int* ws = wall_start_.data();
  const int* wid = wall_id_.data();
  const ContactCoefficients* wcoef = wall_coef_.data();
  PairForce* wout = wall_out_.data();
  Vec3* whist = wall_hist_.data();
  const std::size_t nw = walls_.size();
  Vec3 wpoint[16], wnormal[16], wvel[16];
  std::vector<Vec3> wbuf;
  if (nw > 16) wbuf.resize(3 * nw);
  Vec3* wp = nw > 16 ? wbuf.data() : wpoint;
  Vec3* wn = nw > 16 ? wbuf.data() + nw : wnormal;
  Vec3* wv = nw > 16 ? wbuf.data() + 2 * nw : wvel;
  for (std::size_t k = 0; k < nw; ++k) {
    wp[k] = walls_[k].point_at(time_);
    wn[k] = walls_[k].normal;
    wv[k] = walls_[k].velocity;
  }
  double max_ratio = 0.0;
#pragma omp parallel reduction(max : max_ratio)
  {
    // Each thread owns a contiguous range of home spheres (as schedule(static)).
    // Touching pairs are staged into a small structure-of-arrays batch, the
    // contact law runs over the batch as one vectorised loop, and the results
    // are scattered back; every sphere's sum keeps its order (walls, then pairs
    // in list order), so the forces do not depend on the thread count.
    PairBatch b;  // on the thread's stack (19 KB); not thread_local: TLS defeats the vectoriser
    const int nth = omp_get_num_threads(), tid = omp_get_thread_num();
    const int lo = static_cast<int>(std::int64_t(n) * tid / nth), hi = static_cast<int>(std::int64_t(n) * (tid + 1) / nth);
    // m (the batch's fill) is passed by value, never captured: a captured m
    // lives in memory and its load-add-store chain serialises the staging.
    auto flush = [&](const int m) {
      max_ratio = std::max(max_ratio, batch_contacts<Tangential>(b, m, dt));
      for (int k = 0; k < m; ++k) {
        const int p = b.pair[k], i = b.home[k];
        state[p] = PairState{kHist ? Vec3{b.sx[k], b.sy[k], b.sz[k]} : Vec3{}, b.xi[k]};
        rev[slot[p]] = PairReverse{{-b.fx[k], -b.fy[k], -b.fz[k]},
                                   kHist ? b.laj[k] * Vec3{b.gx[k], b.gy[k], b.gz[k]} : Vec3{}};
        f_home[i] += Vec3{b.fx[k], b.fy[k], b.fz[k]};
        if constexpr (kHist) t_home[i] += b.la[k] * Vec3{b.gx[k], b.gy[k], b.gz[k]};
      }
    };
    int m = 0;
    for (int i = lo; i < hi; ++i) {
      const Vec3 xi_ = x[i], vi = v[i], wi = w[i];
      const double ri = r[i];
      Vec3 fi, ti, dummy;
      for (int c = ws[i]; c < ws[i + 1]; ++c) {
        const int k = wid[c];
        const double xi = ri - dot(xi_ - wp[k], wn[k]);
        Vec3& s = kHist ? whist[c] : dummy;
        if (xi <= 0.0) {
          if (wout[c].xi != 0.0) {
            wout[c] = PairForce{};
            if constexpr (kHist) s = Vec3{};
          }
          continue;
        }
        const Vec3 nrm = -wn[k];
        const double la = ri - 0.5 * xi;
        const Vec3 v_rel = vi - wv[k] + cross(la * wi, nrm);
        const PairForce pf = contact_force<Tangential>(nrm, xi, v_rel, dt, wcoef[c], s);
        wout[c] = pf;
        fi += pf.f;
        if constexpr (kHist) ti += la * pf.g;
        if (xi > max_ratio * ri) max_ratio = xi / ri;
      }
      f_home[i] = fi;
      t_home[i] = ti;
      // Branch-free staging of the near list: every entry is written at slot m
      // and kept (m advances) only when touching; a quarter of the near entries
      // do not touch (half of the whole list's), unpredictably, so a branch on it
      // would be mispredicted often (measured on the whole list: staging only the
      // geometry and gathering the rest for the kept entries is slower).
      for (int e = start[i]; e < near_end[i]; ++e) {
        const int p = near[e].p, j = near[e].j;
        const Vec3 d = x[j] - xi_;
        const double dist2 = norm2(d), sum_r = ri + r[j];
        const bool touch = dist2 < sum_r * sum_r;
        const PairState ps = state[p];  // loaded always: no branch on touch
        if ((ps.xi != 0.0) & !touch) {
          // Apart: clear what the contact left (rare: only when it just ended).
          state[p] = PairState{};
          rev[slot[p]] = PairReverse{};
        }
        b.pair[m] = p; b.home[m] = i;
        b.dx[m] = d.x; b.dy[m] = d.y; b.dz[m] = d.z; b.d2[m] = dist2; b.sum_r[m] = sum_r;
        b.ri[m] = ri; b.rj[m] = r[j];
        const Vec3 dv = vi - v[j], wj = w[j];
        b.dvx[m] = dv.x; b.dvy[m] = dv.y; b.dvz[m] = dv.z;
        b.wix[m] = wi.x; b.wiy[m] = wi.y; b.wiz[m] = wi.z;
        b.wjx[m] = wj.x; b.wjy[m] = wj.y; b.wjz[m] = wj.z;
        const ContactCoefficients& cf = coef[p];
        b.rho[m] = cf.rho; b.c_n[m] = cf.c_n; b.kt_r[m] = cf.kt_r; b.at_r[m] = cf.at_r; b.mu[m] = cf.mu;
        b.sx[m] = ps.s.x; b.sy[m] = ps.s.y; b.sz[m] = ps.s.z;
        m += touch;
        if (m == PairBatch::kSize) { flush(m); m = 0; }
      }
    }
    flush(m);
  }
  if (!meshes_.empty()) max_ratio = std::max(max_ratio, compute_mesh_forces<Tangential>());
  max_overlap_ratio_ = max_ratio;
  peak_overlap_ratio_ = std::max(peak_overlap_ratio_, max_ratio);
}

template <class Tangential>
double Simulation::compute_mesh_forces() {
  for (auto& m : meshes_) m.wall.set_time(time_);
  const double dt = settings_.dt;
  const int n = static_cast<int>(p_.size());
  double max_ratio = 0.0;
  bool overflow = false;
#pragma omp parallel reduction(max : max_ratio) reduction(|| : overflow)
  {
    std::vector<mesh::MeshContact> buf;
    buf.reserve(16);
    mesh::MeshContact cur[kMaxMeshContacts];
    Vec3 s_new[kMaxMeshContacts], f_new[kMaxMeshContacts];
    std::int32_t match[kMaxMeshContacts];
#pragma omp for schedule(static)
    for (int i = 0; i < n; ++i) {
      const double ri = p_.radius[i];
      for (int c = mesh_start_[i]; c < mesh_start_[i + 1]; ++c) {
        MeshCandidate& mc = mesh_cand_[c];
        const mesh::MeshWall& wall = meshes_[mc.mesh].wall;
        const bool fixed = mesh_static_[mc.mesh];  // body frame = world frame, zero velocity
        const mesh::Pose& pose = wall.pose();
        const std::span<const std::uint32_t> tris(mesh_tri_.data() + mesh_tri_start_[c],
                                                  std::size_t(mesh_tri_start_[c + 1] - mesh_tri_start_[c]));
        int m = static_cast<int>(
            mesh::find_contacts(wall.mesh(), tris, fixed ? p_.x[i] : pose.to_body(p_.x[i]), ri, buf));
        if (m > kMaxMeshContacts) { overflow = true; m = kMaxMeshContacts; }
        for (int k = 0; k < m; ++k) {
          cur[k] = buf[k];
          if (!fixed) {
            cur[k].point = pose.to_world(buf[k].point);
            cur[k].normal = pose.dir_to_world(buf[k].normal);
          }
        }
        if (mc.n == 1 && m == 1 && mc.c[0].feature == cur[0].feature && mc.c[0].feature_id == cur[0].feature_id)
          match[0] = 0;  // the common case: the same feature as the last step
        else if (mc.n > 0 && m > 0)
          mesh::match_contacts({mc.c, std::size_t(mc.n)}, {cur, std::size_t(m)}, ri, {match, std::size_t(m)});
        else
          for (int k = 0; k < m; ++k) match[k] = -1;
        Vec3 f, t;
        for (int k = 0; k < m; ++k) {
          Vec3 s = (Tangential::history_size > 0 && match[k] >= 0) ? mc.s[match[k]] : Vec3{};
          const Vec3 nrm = -cur[k].normal;
          const double xi = cur[k].xi, la = ri - 0.5 * xi;
          Vec3 v_rel = p_.v[i] + cross(la * p_.omega[i], nrm);
          if (!fixed) v_rel -= wall.velocity_at(cur[k].point);
          const PairForce pf = contact_force<Tangential>(nrm, xi, v_rel, dt, mesh_coef_[c], s);
          f += pf.f;
          t += la * pf.g;
          s_new[k] = s;
          f_new[k] = pf.f;
          max_ratio = std::max(max_ratio, xi / ri);
        }
        for (int k = 0; k < m; ++k) {
          mc.c[k] = cur[k];
          mc.s[k] = s_new[k];
          mc.f[k] = f_new[k];
        }
        mc.n = m;
        mesh_out_[c] = {f, t};
      }
    }
  }
  if (overflow)
    throw SimulationError("a sphere touches more than " + std::to_string(kMaxMeshContacts) +
                          " distinct faces of one mesh at step " + std::to_string(step_) +
                          ": the mesh has a crevice narrower than a sphere");
  return max_ratio;
}

template <class Tangential>
void Simulation::gather_and_kick(bool kick) {
  const double h = 0.5 * settings_.dt;
  const int n = static_cast<int>(p_.size());
  const Vec3 g = settings_.gravity;
  const int* rev_start = nl_.rev_start.data();
  const int* rev_end = near_rev_end_.data();  // the near entries' shares only
  const PairReverse* rev = pair_rev_.data();
  const int* mstart = mesh_start_.data();
  const MeshOut* mout = mesh_out_.data();
  const double* mass = p_.mass.data();
  const double* inv_mass = p_.inv_mass.data();
  const double* inv_inertia = p_.inv_inertia.data();
  const int* body = p_.body.data();
  Vec3* f_out = p_.f.data();
  Vec3* t_out = p_.torque.data();
  Vec3* v = p_.v.data();
  Vec3* w = p_.omega.data();
  bool bad = false;
#pragma omp parallel for schedule(static) reduction(|| : bad)
  for (int i = 0; i < n; ++i) {
    Vec3 f = f_out[i] + mass[i] * g, t = t_out[i];
    for (int q = rev_start[i]; q < rev_end[i]; ++q) {
      f += rev[q].f;
      if constexpr (Tangential::history_size > 0) t += rev[q].t;
    }
    for (int c = mstart[i]; c < mstart[i + 1]; ++c) {
      f += mout[c].f;
      t += mout[c].t;
    }
    f_out[i] = f;
    t_out[i] = t;
    if (kick && body[i] < 0) {
      v[i] += (h * inv_mass[i]) * f;
      w[i] += (h * inv_inertia[i]) * t;
      // One test: a NaN or infinity in any component makes the sum non-finite.
      bad = bad || !std::isfinite(v[i].x + v[i].y + v[i].z + w[i].x + w[i].y + w[i].z);
    }
  }
  if (bad) non_finite_ = true;
}

void Simulation::rebuild() {
  const std::size_t n = p_.size();
  // Keep the history of touching pairs under persistent keys.
  HistoryMap pair_map, wall_map;
  if (history_) {
    if (!pair_state_.empty())
      for (std::size_t i = 0; i < n; ++i)
        for (int q = nl_.start[i]; q < nl_.start[i + 1]; ++q)
          if (norm2(pair_state_[q].s) > 0.0) pair_map.add(p_.id[i], p_.id[nl_.other[q]], pair_state_[q].s);
    if (!wall_hist_.empty())
      for (std::size_t i = 0; i < n; ++i)
        for (int c = wall_start_[i]; c < wall_start_[i + 1]; ++c)
          if (norm2(wall_hist_[c]) > 0.0) wall_map.add(p_.id[i], wall_id_[c], wall_hist_[c]);
    pair_map.finalize();
    wall_map.finalize();
  }
  if (!meshes_.empty()) old_ids_ = p_.id;
  if (!restoring_ && settings_.sort_every > 0 && rebuilds_ % settings_.sort_every == 0) sort_for_locality();

  nl_.build(p_.x, p_.radius, p_.body, settings_.skin);
  const std::size_t np = nl_.size();
  pair_coef_.resize(np);
  pair_state_.assign(np, PairState{});
  pair_rev_.assign(np, PairReverse{});
  pair_rev_slot_.resize(np);
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    for (int q = nl_.start[i]; q < nl_.start[i + 1]; ++q) {
      const int j = nl_.other[q];
      const double r_eff = p_.radius[i] * p_.radius[j] / (p_.radius[i] + p_.radius[j]);
      const double m_eff = p_.contact_mass[i] * p_.contact_mass[j] / (p_.contact_mass[i] + p_.contact_mass[j]);
      pair_coef_[q] = PairTable::coefficients(pairs_(p_.material[i], p_.material[j]), r_eff, m_eff);
      if (history_ && pair_map.size()) {
        pair_state_[q].s = pair_map.find(p_.id[i], p_.id[j]);
        // The overlap now (-1 if apart), so the force loop clears the history
        // of a pair that separated in this very step (not left stale until it
        // touches again).
        if (norm2(pair_state_[q].s) > 0.0) {
          const double ov = p_.radius[i] + p_.radius[j] - std::sqrt(norm2(p_.x[j] - p_.x[i]));
          pair_state_[q].xi = ov > 0.0 ? ov : -1.0;
        }
      }
    }
  }
  // Wall candidates within r + skin.
  wall_start_.assign(n + 1, 0);
  wall_id_.clear();
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t k = 0; k < walls_.size(); ++k)
      if (walls_[k].distance(p_.x[i], time_) < p_.radius[i] + settings_.skin) wall_id_.push_back(int(k));
    wall_start_[i + 1] = static_cast<int>(wall_id_.size());
  }
  wall_coef_.resize(wall_id_.size());
  wall_out_.assign(wall_id_.size(), PairForce{});
  if (history_) wall_hist_.assign(wall_id_.size(), Vec3{});
  for (std::size_t i = 0; i < n; ++i)
    for (int c = wall_start_[i]; c < wall_start_[i + 1]; ++c) {
      wall_coef_[c] = PairTable::coefficients(pairs_(p_.material[i], walls_[wall_id_[c]].material),
                                              p_.radius[i], p_.contact_mass[i]);
      if (history_ && wall_map.size()) {
        wall_hist_[c] = wall_map.find_exact(p_.id[i], wall_id_[c]);
        // As for pairs: the overlap now, so a contact that ended in this very
        // step has its history cleared by the force loop.
        const PlaneWall& wl = walls_[wall_id_[c]];
        if (norm2(wall_hist_[c]) > 0.0) {
          const double ov = p_.radius[i] - dot(p_.x[i] - wl.point_at(time_), wl.normal);
          wall_out_[c].xi = ov > 0.0 ? ov : -1.0;
        }
      }
    }
  if (!meshes_.empty()) rebuild_mesh_candidates();
  else mesh_start_.assign(n + 1, 0);
  x_at_build_ = p_.x;
  time_at_build_ = time_;
  wall_point_at_build_.resize(walls_.size());
  for (std::size_t k = 0; k < walls_.size(); ++k) wall_point_at_build_[k] = walls_[k].point_at(time_);
  if (!sphere_mat_.empty()) refresh_coefficients();
  ++rebuilds_;
  build_near(false);
}

std::size_t Simulation::near_size() const {
  std::size_t c = 0;
  for (std::size_t i = 0; i < near_end_.size(); ++i) c += near_end_[i] - nl_.start[i];
  return c;
}

void Simulation::build_near(bool expired) {
  // Adapt the near skin to how long the last near list lasted: a list
  // rebuilt every few steps costs more than it saves, one that lasts long
  // can be thinner. The choice never changes the forces.
  const double skin = settings_.skin;
  if (!settings_.near_list) near_skin_ = std::numeric_limits<double>::infinity();  // every entry, never expires
  else if (near_skin_ <= 0.0 || near_skin_ > skin) near_skin_ = 0.25 * skin;
  if (expired && settings_.near_list) {
    const std::int64_t lasted = step_ - near_step_;
    if (lasted < 8) near_skin_ = std::min(skin, 2.0 * near_skin_);
    else if (lasted > 64) near_skin_ = std::max(0.125 * skin, 0.5 * near_skin_);
  }
  const int n = static_cast<int>(p_.size());
  near_.resize(nl_.other.size());
  near_end_.resize(n);
  near_rev_end_.resize(n);
  near_keep_.resize(nl_.other.size());
  const Vec3* x = p_.x.data();
  const double* r = p_.radius.data();
  const double ns = near_skin_;
#pragma omp parallel for schedule(static)
  for (int i = 0; i < n; ++i) {
    int e = nl_.start[i];
    for (int p = nl_.start[i]; p < nl_.start[i + 1]; ++p) {
      const int j = nl_.other[p];
      const double reach = r[i] + r[j] + ns;
      const bool keep = norm2(x[j] - x[i]) < reach * reach;
      near_keep_[p] = keep;
      if (keep) near_[e++] = NearEntry{p, j};
      else pair_state_[p] = PairState{};  // apart and left out until the next build
    }
    near_end_[i] = e;
  }
  // The reverse shares of the near entries only, packed at the start of each
  // sphere's reverse range in the reverse list's order (so the gather sums
  // them in the same order as over the whole list); a left-out entry has no
  // slot (-1). All shares are cleared: the force loop rewrites every touching one.
  const int* rs = nl_.rev_start.data();
  const int* rp = nl_.rev_pair.data();
#pragma omp parallel for schedule(static)
  for (int j = 0; j < n; ++j) {
    int k = rs[j];
    for (int q = rs[j]; q < rs[j + 1]; ++q) {
      const int p = rp[q];
      pair_rev_slot_[p] = near_keep_[p] ? k++ : -1;
      pair_rev_[q] = PairReverse{};
    }
    near_rev_end_[j] = k;
  }
  x_at_near_ = p_.x;
  near_step_ = step_;
  ++near_builds_;
  near_moved_ = false;
}

void Simulation::rebuild_mesh_candidates() {
  const std::size_t n = p_.size();
  // Keep each (sphere, mesh) candidate's contacts under persistent keys.
  std::vector<std::pair<std::pair<std::int64_t, int>, MeshCandidate>> old;
  for (std::size_t i = 0; i + 1 < mesh_start_.size() && i < n; ++i)
    for (int c = mesh_start_[i]; c < mesh_start_[i + 1]; ++c)
      if (mesh_cand_[c].n > 0) old.push_back({{old_ids_[i], mesh_cand_[c].mesh}, mesh_cand_[c]});
  std::sort(old.begin(), old.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  mesh_start_.assign(n + 1, 0);
  mesh_cand_.clear();
  mesh_coef_.clear();
  mesh_tri_start_.assign(1, 0);
  mesh_tri_.clear();
  for (auto& m : meshes_) m.wall.set_time(time_);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t k = 0; k < meshes_.size(); ++k) {
      const auto& mw = meshes_[k].wall;
      const Vec3 xb = mw.pose().to_body(p_.x[i]);
      const std::size_t before = mesh_tri_.size();
      for (std::uint32_t t : mw.grid().candidates(xb)) {
        mesh::ClosestPoint cp;
        if (mesh::sphere_triangle(mw.mesh().geom(t), xb, p_.radius[i] + settings_.skin, cp)) mesh_tri_.push_back(t);
      }
      if (mesh_tri_.size() == before) continue;
      mesh_tri_start_.push_back(static_cast<int>(mesh_tri_.size()));
      MeshCandidate mc;
      mc.mesh = static_cast<int>(k);
      const std::pair<std::int64_t, int> key{p_.id[i], int(k)};
      auto it = std::lower_bound(old.begin(), old.end(), key,
                                 [](const auto& a, const auto& b) { return a.first < b; });
      if (it != old.end() && it->first == key) mc = it->second;
      mesh_cand_.push_back(mc);
      mesh_coef_.push_back(PairTable::coefficients(pairs_(p_.material[i], meshes_[k].material), p_.radius[i],
                                                   p_.contact_mass[i]));
    }
    mesh_start_[i + 1] = static_cast<int>(mesh_cand_.size());
  }
  mesh_out_.assign(mesh_cand_.size(), MeshOut{});
  mesh_static_.resize(meshes_.size());
  for (std::size_t k = 0; k < meshes_.size(); ++k) {
    const mesh::Pose pz = meshes_[k].wall.motion().pose(0.0);
    const mesh::Mat3 I = mesh::Mat3::identity();
    mesh_static_[k] = meshes_[k].wall.motion().is_static() && pz.translation.x == 0 && pz.translation.y == 0 &&
                      pz.translation.z == 0 && pz.rotation.r0.x == I.r0.x && pz.rotation.r1.y == I.r1.y &&
                      pz.rotation.r2.z == I.r2.z && pz.rotation.r0.y == 0 && pz.rotation.r0.z == 0 &&
                      pz.rotation.r1.x == 0 && pz.rotation.r1.z == 0 && pz.rotation.r2.x == 0 && pz.rotation.r2.y == 0;
  }
  mesh_pose_at_build_.resize(meshes_.size());
  for (std::size_t k = 0; k < meshes_.size(); ++k) mesh_pose_at_build_[k] = meshes_[k].wall.pose();
}

void Simulation::sort_for_locality() {
  const std::size_t n = p_.size();
  if (n < 2) return;
  Vec3 lo = p_.x[0], hi = p_.x[0];
  double r_max = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    for (int d = 0; d < 3; ++d) {
      lo[d] = std::min(lo[d], p_.x[i][d]);
      hi[d] = std::max(hi[d], p_.x[i][d]);
    }
    r_max = std::max(r_max, p_.radius[i]);
  }
  double cell = 2.0 * r_max + settings_.skin;
  auto dims = [&](double c) {
    return std::array<long, 3>{long((hi.x - lo.x) / c) + 1, long((hi.y - lo.y) / c) + 1, long((hi.z - lo.z) / c) + 1};
  };
  auto nd = dims(cell);
  while (double(nd[0]) * nd[1] * nd[2] > 8.0 * n + 1000.0) nd = dims(cell *= 1.5);
  // A clump's spheres sort by the cell of its centre of mass and stay together
  // (then by body, then by index): each body's members are contiguous, and
  // the bodies' storage follows (RigidBodies::remap).
  std::vector<std::pair<std::pair<long, long>, std::size_t>> key(n);
  for (std::size_t i = 0; i < n; ++i) {
    const int b = p_.body[i];
    const Vec3 c = b >= 0 ? bodies_.position(b) : p_.x[i];
    const long ix = std::clamp(long((c.x - lo.x) / cell), 0L, nd[0] - 1);
    const long iy = std::clamp(long((c.y - lo.y) / cell), 0L, nd[1] - 1);
    const long iz = std::clamp(long((c.z - lo.z) / cell), 0L, nd[2] - 1);
    key[i] = {{(iz * nd[1] + iy) * nd[0] + ix, b}, i};
  }
  std::stable_sort(key.begin(), key.end());
  std::vector<std::size_t> perm(n);
  bool identity = true;
  for (std::size_t k = 0; k < n; ++k) {
    perm[k] = key[k].second;
    identity = identity && perm[k] == k;
  }
  if (!identity) {
    p_.permute(perm);
    if (!bodies_.empty()) bodies_.remap(perm);
    if (!sphere_mat_.empty()) {
      std::vector<SphereMaterial> m(n);
      for (std::size_t k = 0; k < n; ++k) m[k] = sphere_mat_[perm[k]];
      sphere_mat_ = std::move(m);
    }
  }
}

void Simulation::check_guards() {
  if (max_overlap_ratio_ <= settings_.max_overlap_ratio) return;
  // Find the worst contact to name it.
  int wi = -1, wj = -1;
  double worst = 0.0;
  for (std::size_t i = 0; i < p_.size(); ++i) {
    for (int q = nl_.start[i]; q < nl_.start[i + 1]; ++q) {
      const int j = nl_.other[q];
      const double ratio = pair_state_[q].xi / std::min(p_.radius[i], p_.radius[j]);
      if (ratio > worst) { worst = ratio; wi = int(i); wj = j; }
    }
    for (int c = wall_start_[i]; c < wall_start_[i + 1]; ++c) {
      const double ratio = wall_out_[c].xi / p_.radius[i];
      if (ratio > worst) { worst = ratio; wi = int(i); wj = -1 - wall_id_[c]; }
    }
    for (int c = mesh_start_[i]; c < mesh_start_[i + 1]; ++c)
      for (int k = 0; k < mesh_cand_[c].n; ++k) {
        const double ratio = mesh_cand_[c].c[k].xi / p_.radius[i];
        if (ratio > worst) { worst = ratio; wi = int(i); wj = -1 - int(walls_.size()) - mesh_cand_[c].mesh; }
      }
  }
  std::ostringstream os;
  os << "overlap " << worst << " of the radius exceeds simulation.max_overlap_ratio = "
     << settings_.max_overlap_ratio << " at step " << step_ << " (t = " << time_ << " s): particle id "
     << (wi >= 0 ? p_.id[wi] : -1);
  if (wj >= 0) os << " with particle id " << p_.id[wj];
  else if (wi >= 0 && -1 - wj < int(walls_.size())) os << " with wall '" << walls_[-1 - wj].name << "'";
  else if (wi >= 0) os << " with mesh wall '" << meshes_[-1 - wj - int(walls_.size())].name << "'";
  if (wi >= 0) os << ", speed " << norm(p_.v[wi]) << " m/s";
  os << ". Likely cause: time step too large for the stiffness (dt = " << settings_.dt << " s";
  if (settings_.dt_bound > 0) os << ", bound " << settings_.dt_bound << " s";
  os << "), Young's modulus too low for the load, or an impact faster than simulation.max_expected_speed";
  throw SimulationError(os.str());
}

void Simulation::fail_non_finite() {
  for (std::size_t i = 0; i < p_.size(); ++i) {
    if (!isfinite(p_.x[i]) || !isfinite(p_.v[i]) || !isfinite(p_.omega[i])) {
      std::ostringstream os;
      os << "non-finite state of particle id " << p_.id[i] << " at step " << step_ << " (t = " << time_
         << " s). Likely cause: time step too large (dt = " << settings_.dt << " s"
         << (settings_.dt_bound > 0 ? ", bound " + std::to_string(settings_.dt_bound) + " s" : std::string())
         << ") or an unstable stiffness/velocity combination";
      throw SimulationError(os.str());
    }
  }
  throw SimulationError("non-finite state at step " + std::to_string(step_));
}

double Simulation::kinetic_energy() const {
  return chunked_sum(p_.size(), [&](std::size_t i) {
    if (p_.body[i] >= 0) return 0.0;
    return 0.5 * p_.mass[i] * norm2(p_.v[i]) + 0.5 / p_.inv_inertia[i] * norm2(p_.omega[i]);
  }) + bodies_.kinetic_energy();
}

std::size_t Simulation::contact_count() const {
  std::size_t c = 0;
  for (const auto& o : pair_state_) c += o.xi > 0.0;
  return c;
}

std::vector<Vec3> Simulation::wall_forces() const {
  std::vector<Vec3> out(walls_.size());
  for (std::size_t c = 0; c < wall_id_.size(); ++c) out[wall_id_[c]] -= wall_out_[c].f;
  return out;
}

std::vector<WallLoad> Simulation::wall_loads() const {
  std::vector<WallLoad> out(walls_.size() + meshes_.size());
  for (std::size_t k = 0; k < walls_.size(); ++k) out[k].reference = walls_[k].point_at(time_);
  for (std::size_t k = 0; k < meshes_.size(); ++k)
    out[walls_.size() + k].reference = meshes_[k].wall.motion().pose(time_).translation;
  for (std::size_t i = 0; i < p_.size(); ++i) {
    for (int c = wall_start_[i]; c < wall_start_[i + 1]; ++c) {
      const PairForce& o = wall_out_[c];
      if (o.xi <= 0.0) continue;
      WallLoad& L = out[wall_id_[c]];
      // The force acts at the lever arm r - xi/2, as in the sphere's torque.
      const Vec3 point = p_.x[i] - (p_.radius[i] - 0.5 * o.xi) * walls_[wall_id_[c]].normal;
      L.force -= o.f;
      L.torque += cross(point - L.reference, -o.f);
    }
    for (int c = mesh_start_[i]; c < mesh_start_[i + 1]; ++c) {
      const MeshCandidate& mc = mesh_cand_[c];
      WallLoad& L = out[walls_.size() + mc.mesh];
      for (int k = 0; k < mc.n; ++k) {
        L.force -= mc.f[k];
        const Vec3 point = mc.c[k].point - (0.5 * mc.c[k].xi) * mc.c[k].normal;  // lever arm r - xi/2
        L.torque += cross(point - L.reference, -mc.f[k]);
      }
    }
  }
  return out;
}

std::vector<Vec3> Simulation::mesh_triangle_forces(std::size_t k) const {
  std::vector<Vec3> out(meshes_[k].wall.mesh().num_triangles());
  for (const MeshCandidate& mc : mesh_cand_)
    if (mc.mesh == static_cast<int>(k))
      for (int q = 0; q < mc.n; ++q) out[mc.c[q].triangle] -= mc.f[q];
  return out;
}

std::vector<Simulation::Contact> Simulation::contacts() const {
  std::vector<Contact> out;
  for (std::size_t i = 0; i < p_.size(); ++i)
    for (int q = nl_.start[i]; q < nl_.start[i + 1]; ++q)
      if (pair_state_[q].xi > 0.0)
        out.push_back({int(i), nl_.other[q], pair_state_[q].xi, -pair_rev_[pair_rev_slot_[q]].f});
  return out;
}

std::vector<Simulation::WallContact> Simulation::wall_contacts() const {
  std::vector<WallContact> out;
  const int nw = static_cast<int>(walls_.size());
  for (std::size_t i = 0; i < p_.size(); ++i) {
    for (int c = wall_start_[i]; c < wall_start_[i + 1]; ++c)
      if (wall_out_[c].xi > 0.0) out.push_back({int(i), wall_id_[c], wall_out_[c].xi});
    for (int c = mesh_start_[i]; c < mesh_start_[i + 1]; ++c)
      for (int k = 0; k < mesh_cand_[c].n; ++k)
        if (mesh_cand_[c].c[k].xi > 0.0) out.push_back({int(i), nw + mesh_cand_[c].mesh, mesh_cand_[c].c[k].xi});
  }
  return out;
}

void Simulation::set_sphere_materials(std::vector<SphereMaterial> m) {
  if (!m.empty() && m.size() != p_.size())
    throw std::invalid_argument("set_sphere_materials: " + std::to_string(m.size()) + " entries for " +
                                std::to_string(p_.size()) + " spheres");
  // Unchanged properties (flat tables, or temperatures that did not move the
  // tables' values): the cached coefficients are already right.
  const bool same = m.size() == sphere_mat_.size() &&
                    std::equal(m.begin(), m.end(), sphere_mat_.begin(), [](const SphereMaterial& a, const SphereMaterial& b) {
                      return a.youngs_modulus == b.youngs_modulus && a.poisson_ratio == b.poisson_ratio &&
                             a.friction == b.friction && a.beta == b.beta;
                    });
  if (same && !m.empty()) return;
  sphere_mat_ = std::move(m);
  if (nl_.start.size() != p_.size() + 1) return;  // before setup(): the first build applies them
  if (sphere_mat_.empty()) {
    rebuild();  // back to the materials' coefficients (history is kept across the build)
    return;
  }
  refresh_coefficients();
}

namespace {
PairProperties combine(const Simulation::SphereMaterial& a, const Simulation::SphereMaterial& b, double a_t) {
  PairProperties p;
  p.y_star = 1.0 / ((1 - a.poisson_ratio * a.poisson_ratio) / a.youngs_modulus +
                    (1 - b.poisson_ratio * b.poisson_ratio) / b.youngs_modulus);
  const double ga = a.youngs_modulus / (2.0 * (1.0 + a.poisson_ratio));
  const double gb = b.youngs_modulus / (2.0 * (1.0 + b.poisson_ratio));
  p.g_star = 1.0 / ((2 - a.poisson_ratio) / ga + (2 - b.poisson_ratio) / gb);
  p.k_t = 8.0 * p.g_star;
  p.mu = 0.5 * (a.friction + b.friction);
  p.beta = 0.5 * (a.beta + b.beta);
  p.a_t = a_t;
  return p;
}
}  // namespace

void Simulation::refresh_coefficients() {
  const std::size_t n = p_.size();
  const SphereMaterial* sm = sphere_mat_.data();
  auto wall_side = [&](int material) {
    const Material& m = materials_[material];
    return SphereMaterial{m.youngs_modulus, m.poisson_ratio, pairs_(material, material).mu,
                          pairs_(material, material).beta};
  };
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i)
    for (int q = nl_.start[i]; q < nl_.start[i + 1]; ++q) {
      const int j = nl_.other[q];
      const double r_eff = p_.radius[i] * p_.radius[j] / (p_.radius[i] + p_.radius[j]);
      const double m_eff = p_.contact_mass[i] * p_.contact_mass[j] / (p_.contact_mass[i] + p_.contact_mass[j]);
      pair_coef_[q] = PairTable::coefficients(
          combine(sm[i], sm[j], pairs_(p_.material[i], p_.material[j]).a_t), r_eff, m_eff);
    }
  for (std::size_t i = 0; i < n; ++i) {
    for (int c = wall_start_[i]; c < wall_start_[i + 1]; ++c) {
      const int wm = walls_[wall_id_[c]].material;
      wall_coef_[c] = PairTable::coefficients(combine(sm[i], wall_side(wm), pairs_(p_.material[i], wm).a_t),
                                              p_.radius[i], p_.contact_mass[i]);
    }
    for (int c = mesh_start_[i]; c < mesh_start_[i + 1]; ++c) {
      const int wm = meshes_[mesh_cand_[c].mesh].material;
      mesh_coef_[c] = PairTable::coefficients(combine(sm[i], wall_side(wm), pairs_(p_.material[i], wm).a_t),
                                              p_.radius[i], p_.contact_mass[i]);
    }
  }
}

std::size_t Simulation::memory_bytes() const {
  const std::size_t n = p_.size();
  std::size_t b = n * (5 * sizeof(Vec3) + 5 * sizeof(double) + 2 * sizeof(int) + sizeof(std::int64_t));
  b += x_at_build_.capacity() * sizeof(Vec3);
  b += (nl_.start.capacity() + nl_.other.capacity() + nl_.rev_start.capacity() + nl_.rev_pair.capacity()) * sizeof(int);
  b += pair_coef_.capacity() * sizeof(ContactCoefficients) + pair_state_.capacity() * sizeof(PairState) +
       pair_rev_.capacity() * sizeof(PairReverse) + near_.capacity() * sizeof(NearEntry) +
       (near_end_.capacity() + near_rev_end_.capacity()) * sizeof(int) + near_keep_.capacity() +
       x_at_near_.capacity() * sizeof(Vec3) +
       pair_rev_slot_.capacity() * sizeof(int);
  b += wall_coef_.capacity() * sizeof(ContactCoefficients) + wall_hist_.capacity() * sizeof(Vec3) +
       wall_out_.capacity() * sizeof(PairForce) + (wall_start_.capacity() + wall_id_.capacity()) * sizeof(int);
  return b;
}

TimeStepBounds Simulation::time_step_bounds(const Particles& p, const std::vector<Material>& materials,
                                            const PairTable& pairs, const std::vector<PlaneWall>& walls,
                                            double expected_speed) {
  TimeStepBounds b;
  b.expected_speed = expected_speed;
  b.rayleigh = std::numeric_limits<double>::infinity();
  b.hertz = std::numeric_limits<double>::infinity();
  const int nm = static_cast<int>(materials.size());
  std::vector<double> r_min(nm, std::numeric_limits<double>::infinity());
  std::vector<double> m_min(nm, std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Material& m = materials[p.material[i]];
    b.rayleigh = std::min(b.rayleigh, rayleigh_time(p.radius[i], m.density, m.shear_modulus(), m.poisson_ratio));
    if (p.radius[i] < r_min[p.material[i]]) {
      r_min[p.material[i]] = p.radius[i];
      m_min[p.material[i]] = p.contact_mass[i];
    }
  }
  for (int a = 0; a < nm; ++a) {
    if (!std::isfinite(r_min[a])) continue;
    for (int c = 0; c < nm; ++c) {
      if (!std::isfinite(r_min[c])) continue;
      const double r_eff = r_min[a] * r_min[c] / (r_min[a] + r_min[c]);
      const double m_eff = m_min[a] * m_min[c] / (m_min[a] + m_min[c]);
      b.hertz = std::min(b.hertz, hertz_contact_time(m_eff, r_eff, pairs(a, c).y_star, expected_speed));
    }
    for (const auto& w : walls)
      b.hertz = std::min(b.hertz, hertz_contact_time(m_min[a], r_min[a], pairs(a, w.material).y_star, expected_speed));
  }
  return b;
}

}  // namespace dem
