// Cosserat rod model of a drill-string in a vertical or deviated borehole and its time
// integrators. The borehole's centreline is given as arc samples (StringLayout.centreline);
// the wall contact is measured from it by a closest-point search per node.
//
// Numerics only: scalars and arrays in, preallocated arrays out. No I/O, no Python objects and
// no allocation inside the time loop (all work arrays are sized in the constructor).
//
// Discretisation (staggered, as in PyElastica): positions and translational velocities live on
// the n+1 nodes; orientations (unit quaternions, body -> lab) and spatial angular velocities on
// n+1 rotating "links": link 0 is the top drive (spins about z only), link e+1 is element e;
// the bit/BHA is rigidly fixed to the last element. Every element has its own length and
// section (StringLayout: a stepped string of drill pipe, heavy-weight pipe and collars).
// Joint k (k = 0..n-1) is a bending/torsion spring between links k and k+1, from the centre
// of element k-1 (the top drive for k = 0) to the centre of element k (to the bit for the
// last joint), so the joints add up to the string length; across a section change its two
// halves act in series. The lab frame has z pointing down (depth); s = 0 is the top drive.
// Unknowns of one implicit step are ordered in n+1 blocks of 6: block i holds the increment of
// node i's position (3) and of link i's rotation vector (3, spatial). Every residual block
// couples only with its neighbours, so the Newton matrix is block tridiagonal.
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "block_tridiagonal.hpp"
#include "so3.hpp"

namespace uqdrill {

// Every field of the configuration, once: X(type, name). The binding exposes exactly these,
// and check_config() refuses a configuration in which any of them was left unset.
#define UQDRILL_ROD_CONFIG_FIELDS(X)                                                         \
    /* string (the sections of the elements are in StringLayout) */                          \
    X(int, n_elements) X(double, gravity)                                                    \
    /* top drive; top_axial_fixed 1: fixed height, 0: constant hook load */                  \
    X(double, top_mass) X(double, top_inertia) X(double, kp) X(double, ki)                   \
    X(double, omega_target) X(int, top_axial_fixed)                                          \
    /* top_servo_stiffness > 0 (N/m; with top_axial_fixed 0): the top follows the height   */ \
    /* z(0) + top_axial_speed t (m/s, positive down) on a critically damped spring         */ \
    X(double, top_axial_speed) X(double, top_servo_stiffness)                                \
    /* bit / BHA; bit_pinned 1: pinned at the hole axis, 0: free inside the wall contact */  \
    X(double, bit_mass) X(double, bit_inertia) X(double, rock_stiffness) X(int, bit_pinned)  \
    /* borehole wall (wall_stiffness in N/m per m of string; clearances in StringLayout) */  \
    X(double, wall_stiffness) X(double, wall_friction) X(double, friction_regularisation)    \
    /* Tucker-Wang bit torque; force_from_contact 1: F = rock contact force, 0: F = WOB */   \
    X(double, a1) X(double, a2) X(double, a3) X(double, a4) X(double, a5)                    \
    X(double, epsilon) X(double, wob) X(int, force_from_contact)                             \
    /* damping per unit length (N s/m^2 and N s) */                                          \
    X(double, damping_translational) X(double, damping_rotational)                           \
    /* numerics; integrator 0: generalized-alpha (implicit, adaptive), 1: explicit */        \
    X(int, integrator) X(double, rho_inf) X(double, rho_inf_lateral) X(double, rtol)         \
    X(double, atol_position) X(double, atol_rotation) X(double, dt_initial)                  \
    X(double, dt_min) X(double, dt_max)                                                      \
    X(double, dt_explicit) X(int, max_newton_iterations) X(double, newton_tol)                 \
    /* Newton matrix 0: analytic tangent, 1: finite differences (verification) */          \
    X(int, newton_matrix)

// Value of an unset field. There are deliberately no physical or numerical defaults here: the
// only defaults are those of the Python parameter classes (uqdrill/params/_model.py), whose
// mapping (uqdrill/simulation/_simulate.py) sets every field.
template <class T>
constexpr T unset_value();
template <>
constexpr int unset_value<int>() { return std::numeric_limits<int>::min(); }
template <>
constexpr double unset_value<double>() { return std::numeric_limits<double>::quiet_NaN(); }

struct RodConfig {
#define UQDRILL_DECLARE_FIELD(type, name) type name = unset_value<type>();
    UQDRILL_ROD_CONFIG_FIELDS(UQDRILL_DECLARE_FIELD)
#undef UQDRILL_DECLARE_FIELD
};

// Throws std::invalid_argument naming the first field that is unset or that would make the
// numerics meaningless or non-terminating (non-positive steps or tolerances, a step range
// dt_min <= dt_initial <= dt_max that does not hold, fewer than 2 elements, ...).
void check_config(const RodConfig& c);

// Per-element sections, per-node wall contact and the stabilisers of a string (SI units).
// Sizes: n elements, n + 1 nodes, m stabilisers; check_layout() refuses anything else.
struct StringLayout {
    // element e = 0..n-1, top to bottom
    std::vector<double> element_length, area, second_moment, density, youngs_modulus,
        shear_modulus;
    // node i = 0..n: radial clearance of the axis to the borehole wall, and the radius of the
    // pipe's contact surface (the friction lever arm)
    std::vector<double> node_clearance, node_radius;
    // stabiliser s = 0..m-1: node it acts on, its radial clearance, contact stiffness (N/m,
    // a concentrated spring) and blade radius (the friction lever arm)
    std::vector<int> stabiliser_node;
    std::vector<double> stabiliser_clearance, stabiliser_stiffness, stabiliser_radius;
    // borehole centreline: m >= 2 arc samples of 10 values each, MD (increasing), position
    // (3), unit tangent (3) and principal normal (3, unused by the core: between two samples
    // the path is the circular arc through their tangents). Empty: the vertical hole along z.
    std::vector<double> centreline;
};

// Throws std::invalid_argument for sizes that do not match c.n_elements, or an entry that is
// not finite and positive (radii and clearances: >= 0 and > 0), or a stabiliser node out of
// range, or a centreline that is not m >= 2 samples of increasing MD and unit tangents.
void check_layout(const RodConfig& c, const StringLayout& layout);

// Indices of the scalar output channels (one row of the output buffer).
enum Channel : int {
    CH_BIT_SPEED = 0,
    CH_TOP_SPEED,
    CH_BIT_ANGLE,
    CH_TOP_ANGLE,
    CH_TOP_TORQUE,
    CH_TOB,
    CH_BIT_FORCE,
    CH_ROP,
    CH_BIT_Z,
    CH_TOP_Z,
    CH_WALL_FORCE,
    CH_MAX_RADIAL,
    CH_KINETIC_ENERGY,
    CH_POTENTIAL_ENERGY,
    CH_EXTERNAL_WORK,
    CH_DISSIPATED,
    CH_HOOK_LOAD,
    N_SCALAR_CHANNELS  // followed by 2 * n_monitor lateral x, y values
};

// Status codes of Rod::advance.
enum Status : int {
    STATUS_RUNNING = 1,    // reached the requested time, more to do
    STATUS_OK = 0,         // reached the end of the output grid
    STATUS_NONFINITE = -1,  // a state value became NaN/inf
    STATUS_STEP_TOO_SMALL = -2,  // Newton / error control could not proceed above dt_min
    STATUS_DIVERGED = -3,   // physically meaningless state (strain or offset out of range)
    // set by the caller of advance() (the binding), not by the core:
    STATUS_STEP_BUDGET = -4,  // the budget of step attempts is used up
    STATUS_WALL_BUDGET = -5,  // the wall-clock budget is used up
    STATUS_PAUSED = 2,        // advance() did its max_attempts before reaching t_stop
};

struct Counters {
    int64_t steps = 0;
    int64_t rejected = 0;
    int64_t newton_iterations = 0;
    int64_t jacobians = 0;
    int64_t residuals = 0;
    int64_t closest_point_moves = 0;  // arc moves of the closest-point walks (cost check)
    int64_t closest_point_calls = 0;
};

class Rod {
public:
    Rod(const RodConfig& cfg, const StringLayout& layout);

    // Static equilibrium: string hanging, bit on bottom at the WOB, not rotating; the lateral
    // imperfection (n+1 x 2, metres) is added to the node positions and the element frames are
    // aligned with the perturbed centre-line (x: (n+1, 3), q: (n+1, 4), w: (n+1, 3)).
    void init_static(const double* imperfection_xy);
    // Initial state given by the caller (a static string in a curved hole: positions x
    // (n+1, 3) and frames q (n+1, 4), at rest) with the hook load that holds it; the rock
    // surface is put where the bit presses on it with the WOB, along the hole's axis there.
    void init_state(const double* x, const double* q, double hook_load);
    // Relax the current state to static equilibrium (friction off, top drive's spin held):
    // Newton iterations to a residual below tol times the largest node weight; returns the
    // iterations, or -1 if it did not get there in max_iter (*residual: the relative one).
    int relax_static(double tol, int max_iter, double* residual = nullptr);
    // Foot of node i's position x on the centreline: the radial offset x - c(s*),
    // perpendicular to the tangent t(s*) (returned in *tangent); *md gets s*.
    V3 centreline_offset(int i, const V3& x, V3* tangent, double* md = nullptr) const;
    // Centreline point, unit tangent and curvature vector at MD s (clamped to the samples).
    void centreline_at(double s, V3* c, V3* t, V3* kv) const;
    int n_centreline_samples() const { return static_cast<int>(cl_md_.size()); }

    // Output grid (strictly increasing times) and monitor points (node index and linear weight
    // towards index+1). Everything is copied; the output buffer (n_times x n_channels,
    // row-major) is allocated here and owned by the rod. A new call allocates a new buffer:
    // holders of the previous one (output_buffer()) keep it alive.
    void set_output(const double* times, int n_times, const int* monitor_nodes,
                    const double* monitor_weights, int n_monitor);
    std::shared_ptr<const std::vector<double>> output_buffer() const { return out_; }

    // Integrate until the simulated time reaches t_stop (or the end of the output grid). With
    // max_attempts >= 0 it returns STATUS_PAUSED, between two steps, once it has made that
    // many step attempts (accepted + rejected) in this call, so a caller can check for
    // interrupts and budgets and call again.
    int advance(double t_stop, int64_t max_attempts = -1);

    // Bytes the rod allocates for n_elements elements, n_times output rows and n_monitor
    // lateral monitor points (work arrays and output buffer).
    static double memory_bytes(double n_elements, double n_times, double n_monitor);

    // State access for verification (arrays sized as documented in bindings.cpp).
    void get_state(double* x, double* v, double* q, double* w) const;
    void set_state(const double* x, const double* v, const double* q, const double* w);
    // the rock surface: the plane {x : x . t_bit = rock_depth} across the hole's axis t_bit at
    // the bit (in a vertical hole, the depth z of the rock)
    void set_rock_depth(double z) { z_rock_ = z; }
    double rock_depth() const { return z_rock_; }
    double hook_load() const { return hook_load_; }
    void channels_now(double* out) const;
    // Newton matrix of a step of size dt with increments d (6 per block) from the current
    // state, analytic or by finite differences, copied to lower/diag/upper (36 per block);
    // for verification (the next step assembles its own).
    void newton_matrix(const double* d, double dt, bool analytic, double* lower, double* diag,
                       double* upper);

    double time() const { return t_; }
    double dt() const { return dt_; }
    Counters counters() const {
        Counters c = counters_;
        c.closest_point_moves = cp_moves_;
        c.closest_point_calls = cp_calls_;
        return c;
    }
    int failure_index() const { return fail_index_; }
    double failure_time() const { return fail_time_; }
    int n_outputs_written() const { return out_next_; }
    int n_output_times() const { return n_out_; }
    double max_penetration() const { return max_penetration_; }
    int n_channels() const { return N_SCALAR_CHANNELS + 2 * n_monitor_; }
    int n_elements() const { return n_; }

private:
    // powers and diagnostics of the loads at one state
    struct LoadPowers {
        double top_torque = 0.0, bit_torque = 0.0, rop = 0.0, wall_force = 0.0;
        double external = 0.0, dissipated = 0.0, servo_force = 0.0;
    };

    // ---- loads (loads.cpp): one function per load, each adds its force and tangent ----
    void forces(const double* x, const double* q, const double* vel, double t, double phi_top,
                double* f, bool record, bool tangent = false);
    void non_elastic_loads(const double* x, const double* vel, double t, double phi_top,
                           double* f, bool record, bool tangent, LoadPowers* p);
    void frames(const double* q);  // rot_ from the links' quaternions
    void load_elastic_elements(const double* x, double* f, bool tangent);
    void load_elastic_joints(const double* q, double* f, bool tangent);
    bool joint_torque_pair(int k, const double* q, double* f) const;
    bool joint_torque_quad(int k, const double* q, double* f) const;
    void element_forces_pair(int e, const double* x, double* f) const;
    void load_gravity(double* f) const;
    void load_mud_damping(const double* vel, double* f, bool tangent, LoadPowers* p);
    void load_wall_contact(const double* x, const double* vel, double* f, bool record,
                           bool tangent, LoadPowers* p);
    void load_top_drive(const double* x, const double* vel, double t, double phi_top,
                        double* f, bool tangent, LoadPowers* p);
    double load_rock_contact(const double* x, double* f, bool tangent);
    void load_bit_torque(const double* vel, double fc, double* f, bool tangent, LoadPowers* p);
    double tucker_wang(double omega, double force, double* rop, double* dtdw = nullptr,
                       double* dtdf = nullptr) const;
    // radial penalty contact (stiffness k, N/m) of node i outside `clearance`, with Coulomb
    // friction at lever arm `radius`; adds to f, returns the normal force
    double radial_contact(int slot, int i, double k, double clearance, double radius,
                          const double* x, const double* vel, double* f, bool record,
                          bool tangent, LoadPowers* p);
    M3 contact_penalty_tangent(double k, double clearance, const V3& d, const V3& t) const;
    // Newton matrix update for contacts that opened or closed since it was made: adds or
    // removes their penalty tangents and refactorises from the first row they touch; false
    // if it cannot (friction on, or the rock contact changed): then the matrix is made anew
    bool update_contact_tangents();
    void contact_friction(double k, double clearance, double radius, const V3& d,
                          const V3& v, const V3& wm, V3* ff, V3* tq, V3* vc) const;
    // a pinned bit in a hole whose axis at the bit is not z: a stiff spring to the axis
    void load_bit_pin(const double* x, double* f, bool tangent);
    // twist of link quaternion q about the hole's axis at the bit, from the frame that
    // takes z onto that axis by the minimal rotation
    double bit_twist(const double* q) const;
    // the closest-point caches walked from the top down (after a state is set)
    void reset_feet() const;
    void arc_eval(int k, double s, V3* c, V3* t, V3* kv) const;
    // diagnostics (recorded channels and powers) of the current state, without the elastic
    // loads; also refreshes rot_
    void record_diagnostics();

    // ---- integrator (integrator.cpp): generalized-alpha, Newton, step control ----
    void consistent_acceleration();
    void angular_acceleration(int j, double* out) const;
    void configure_from_increment(const double* d);
    void residual(const double* d, double* r, bool tangent = false);
    void newton_matrix_analytic(const double* d);
    void newton_matrix_finite_difference(const double* d);
    bool implicit_step(double dt, double* err_norm);
    void accept_implicit();
    void normalise_quaternions();
    void finish_step(double p_ext_old, double p_diss_old);
    void explicit_step(double dt);

    // ---- state and output (rod.cpp) ----
    void record_outputs(double t_old, const double* ch_old, double t_new, const double* ch_new);
    int check_state();

    RodConfig c_;
    int n_;        // elements
    int nl_;       // rotating links = n + 1 (top drive, n elements)
    int nb_;       // blocks = n + 1
    int ndof_;
    // per element e: undeformed length, shear GA and axial EA stiffness (N)
    std::vector<double> elem_len_, shear_stiff_, axial_stiff_;
    // per joint k: bending EI and torsional G Ip stiffness (N m^2), of the two half elements
    // in series
    std::vector<double> bend_stiff_, twist_stiff_;
    std::vector<double> bend_per_len_, twist_per_len_;  // the same divided by the joint length
    std::vector<double> inv_elem_len_, half_inv_joint_len_;  // 1 / h_e, 0.5 / l_k
    std::vector<double> stretch_lo2_, stretch_hi2_;  // (0.9 h_e)^2, (1.1 h_e)^2: the state check
    // per node: wall clearance and contact radius; stabilisers
    std::vector<double> node_clearance_, node_radius_;
    std::vector<double> node_open_r2_;  // c^2 (1 - 1e-9): a vertical hole's node surely open below
    std::vector<double> node_diverged_r2_;  // 100 c^2: the state check's offset bound
    std::vector<int> stab_node_;
    std::vector<double> stab_clearance_, stab_stiffness_, stab_radius_;
    // centreline: per sample MD, position, unit tangent; per arc its dogleg and sinc(dogleg)
    std::vector<double> cl_md_, cl_pos_, cl_t_, cl_beta_, cl_sinc_;
    bool vertical_axis_ = false;  // the centreline is the z axis (one straight arc)
    // closest-point caches per node: arc of the last foot and its MD (mutable: a cache)
    mutable std::vector<int> seg_;
    mutable std::vector<double> foot_;
    mutable std::vector<double> radial_;     // offsets of the nodes (channels_now's work array)
    mutable std::vector<double> radial_sq_;  // and their squared lengths
    mutable int64_t cp_moves_ = 0, cp_calls_ = 0;
    // the hole's axis at the bit (rock contact normal, bit torque axis), the minimal rotation
    // taking z onto it, and a bit pinned by a spring (the axis is not z) instead of fixed dofs
    V3 t_bit_{0.0, 0.0, 1.0};
    double q_bit_ref_[4] = {1.0, 0.0, 0.0, 0.0};
    bool pin_spring_ = false;
    bool relax_wob_ = false;  // relax_static: the rock pushes with the WOB
    // the top drive's height servo (top_servo_stiffness > 0): its damping (critical, with the
    // top node's mass) and the height it starts from
    double servo_damping_ = 0.0, servo_z0_ = 0.0;
    // generalized-alpha coefficients per dof component (x, y, z, phi_x, phi_y, phi_z):
    // rho_inf on the axial and torsional components (2, 5), rho_inf_lateral on the others
    double am_[6], af_[6], gamma_[6], beta_[6];

    // lumped properties
    std::vector<double> node_mass_, node_len_, joint_len_;
    std::vector<double> link_inertia_;  // body diag, 3 per link (top drive, elements)
    std::vector<uint8_t> fixed_;        // per dof
    std::vector<int> fixed_dofs_;       // the indices of the fixed dofs (update_fixed_dofs)
    std::vector<unsigned long long> free_mask_;  // per dof: all ones if free, 0 if fixed
    void update_fixed_dofs();           // after any change of fixed_

    // state at t_; dt_: the current time step
    double t_ = 0.0, dt_ = 0.0;
    double dt_cap_ = 1e300;  // step cap after a Newton failure
    double phi_top_ = 0.0, bit_angle_ = 0.0, hook_load_ = 0.0, z_rock_ = 0.0;
    double ext_work_ = 0.0, dissipated_ = 0.0;
    std::vector<double> x_, q_, vel_, acc_, pacc_;  // acc: true acceleration, pacc: gen-alpha a
    // trial state of the current step
    std::vector<double> xt_, qt_, velt_, acct_, pacct_;
    double phit_ = 0.0;
    // work arrays
    std::vector<double> d_, dpert_, r_, rpert_, f_, delta_, rot_;  // rot_: 9 per link
    // Newton matrix (factorised) and the loads' tangents: -df/d(x, phi), -df/d(v, w)
    BlockTridiagonal newton_, stiffness_, damping_;
    bool newton_valid_ = false;
    double newton_dt_ = -1.0;
    int last_iterations_ = 0;  // Newton iterations of the last step
    // which contacts (nodes, stabilisers, rock) are closed at the last forces() call, and at
    // the state the Newton matrix was assembled at: the matrix is refreshed when they differ
    std::vector<uint8_t> contact_, newton_contact_;
    std::vector<double> contact_tangent_;  // 9 per contact slot: its tangent in the matrix
    std::vector<double> contact_geom_;     // 6 per contact slot: offset d and axis tangent t
    // diagnostics recorded by forces() when record = true
    double rec_top_torque_ = 0.0, rec_tob_ = 0.0, rec_bit_force_ = 0.0, rec_rop_ = 0.0;
    double rec_wall_force_ = 0.0, rec_power_ext_ = 0.0, rec_power_diss_ = 0.0;
    double rec_servo_force_ = 0.0;  // the height servo's upward force on the top drive
    double max_penetration_ = 0.0;

    // output
    std::vector<double> out_times_;
    int n_out_ = 0, out_next_ = 0;
    std::vector<int> mon_nodes_;
    std::vector<double> mon_w_;
    int n_monitor_ = 0;
    std::shared_ptr<std::vector<double>> out_;
    std::vector<double> ch_prev_, ch_new_;
    bool ch_prev_valid_ = true;  // ch_prev_ holds the channels of the current state
    int advance_steps(double t_stop, int64_t max_attempts);

    Counters counters_;
    int fail_index_ = -1;
    double fail_time_ = 0.0;
};

}  // namespace uqdrill
