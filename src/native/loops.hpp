// The closed loops around the law, compiled: the continuous RK4 of gid_pin/sim/simulate.py and the
// sampled loop of gid_pin/sim/sampled.py against the Pinocchio plant of gid_pin/sim/plants.py.
//
// Python keeps everything that is not arithmetic: the reference is sampled there (any Reference,
// an expression included) and handed over in chunks; progress is reported between chunks; a failure
// is returned as a code with the state where it happened, and Python rebuilds the message.
#pragma once

#include <deque>
#include <vector>

#include "law.hpp"
#include "observer.hpp"

namespace gid {

// Row-major views of the log arrays that Python allocated (one row per logged step).
struct LogView {
  double *t, *q, *u, *u_r, *q_r, *qd_r, *F, *e_q, *phi, *e_u_norm, *realisation;
  int nq, nv;
  void add(long row, double time, const VectorXd& q_, const VectorXd& u_, const LawOut& s, const VectorXd& F_);
};

// A reference sample block: rows of [q_r | qd_r | qdd_r] (3 nv columns), row-major.
struct RefView {
  const double* data;
  int nv;
  void get(long row, VectorXd& q, VectorXd& qd, VectorXd& qdd) const;
};

// LOOP_COMP: the compensation refused the tick (law_status 1: its force not finite, 2: past its bound)
enum LoopCode { LOOP_OK = 0, LOOP_LAW = 1, LOOP_STATE = 2, LOOP_TICK = 3, LOOP_COMP = 4 };

// Where a chunk of a loop stopped.
struct LoopStop {
  int code = LOOP_OK;
  long k = 0;           // the step (or tick) reached: the next one to run, or the failing one
  int law_status = 0;   // LawOut.status where code == LOOP_LAW
  long rows = 0;        // log rows written so far
  // the state at a failing stage of the law (code LAW), or the new state that failed the check (STATE)
  double t_fail = 0.0;
};

// Is (q, u, u_r) a state the loop goes on from?  (simulate._state_problem: finite, |u|, |u_r| <= threshold)
bool state_ok(const VectorXd& q, const VectorXd& u, const VectorXd& u_r, double threshold);

// The continuous RK4 of simulate._simulate_rk4, steps k0 <= k < k1.  times[k - k0] .. times[k1 - k0]
// are the step boundaries; ref has rows 2 (k - k0) (at times[k - k0]) and 2 (k - k0) + 1 (the midpoint).
// plant: the model whose ABA integrates (the controller's model by default).  q, u, u_r are updated
// in place; on failure they hold the state at the start of the failing step, and q_bad, u_bad, ur_bad
// the new state that failed the check (code STATE).
LoopStop rk4(Law& law, const pinocchio::Model& plant, pinocchio::Data& plant_data, VectorXd& q, VectorXd& u,
             VectorXd& u_r, const double* times, const RefView& ref, long k0, long k1, long log_every,
             double threshold, LogView& log, long row, VectorXd& q_bad, VectorXd& u_bad, VectorXd& ur_bad);

struct PlantParams {
  VectorXd viscous, coulomb;
  double coulomb_velocity, plant_dt;
  bool friction;
};

struct TickParams {
  double dt, duration, threshold, error_bound;
  long n_ticks, log_every;
  int delay;
  VectorXd bound;       // |F_i| <= bound_i (the watchdog's; inf without)
  VectorXd saturation;  // empty: no clipping
  VectorXd noise_q, noise_u;  // standard deviations (all zero: noiseless)
};

struct TickState {
  std::deque<VectorXd> pending;
  VectorXd peak, F_prev;
  VectorXd F_fail, e_fail;  // the compensated command and e_q of a tick the compensation refused (LOOP_COMP)
  double chatter_sum = 0.0;
  bool has_prev = false;
};

// The sampled loop of gid_pin/sim/loop.py with the Pinocchio plant, ticks k0 <= k < k1.  ref has
// one row per tick; z has rows 2 (k - k0) and 2 (k - k0) + 1 of standard normals (noise on q, on u).
// comp: the compensation of gid_pin/control/compensation (the model's friction, the momentum observer and the
// learnt Coulomb friction, Compensated's compiled core), or nullptr.  step_times[k] receives the wall time [s]
// of the law, its checks and the compensation at tick k.
LoopStop sampled(Law& law, Observer* comp, const pinocchio::Model& plant, pinocchio::Data& plant_data,
                 const PlantParams& pp, const TickParams& tp, TickState& st, VectorXd& q, VectorXd& u, VectorXd& u_r,
                 VectorXd& q_m, VectorXd& u_m, const RefView& ref, const double* z, long k0, long k1,
                 double* step_times, LogView& log, long row);

// The friction's stiffness at q [1/s]: the largest lambda of D x = lambda M(q) x, D = diag(b + c / v_c), the
// largest slope of b u + c tanh(u / v_c) (at u = 0) through M^-1; 0 without friction (plants/pinocchio.py).
double friction_stiffness(const pinocchio::Model& plant, pinocchio::Data& plant_data, const PlantParams& pp,
                          const VectorXd& q);

// RK4 is stable on u_dot = -lambda u for lambda h <= 2.785: the steps keep lambda h <= STABLE_STEP.
constexpr double STABLE_STEP = 2.0;

// The RK4 step at q: plant_dt, or STABLE_STEP / friction_stiffness where that is shorter.
double plant_step(const pinocchio::Model& plant, pinocchio::Data& plant_data, const PlantParams& pp,
                  const VectorXd& q);

// PinocchioPlant.advance: RK4 steps of at most plant_step(q) over h [s] with F held, (q, u) updated in place.
void advance(const pinocchio::Model& plant, pinocchio::Data& plant_data, const PlantParams& pp, VectorXd& q,
             VectorXd& u, const VectorXd& F, double h);

}  // namespace gid
