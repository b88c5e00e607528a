// Contact laws (MODEL.md "Contact forces"; Hu et al. 2004 eqs. for F_n, F_s, F_wall).
//
// Sign conventions, used everywhere in physics/: for a contact of body i with body j, n is the
// unit vector from j to i, delta > 0 the overlap, v_n = (v_i - v_j) . n (negative while the bodies
// approach), t = (-n_y, n_x), and the sliding speed of i's surface against j's at the contact
// point is v_s = (v_i - v_j) . t - (a_i w_i + a_j w_j), the paper's V_ij with its lever arms d/2
// taken to the middle of the overlap, a = r - delta/2 (see World::forces_impl). A positive normal
// force pushes i away from j.
//
// Each normal law is an evaluator struct (HOOMD-style) so the force loop is a template over it and
// the law is inlined: never a virtual call per contact. The laws are templates over the value
// type, so one formula serves a double and a vector of eight (physics/simd.hpp, the pair
// kernel's AVX-512 path); positive() and clamp_sym() are the only operations that need a select.
#pragma once
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "scene/scene.hpp"

namespace granflow::physics {

// max(0, x) as std::max(0.0, x) computes it: 0 for a NaN or either zero.
inline double positive(double x) {
    return 0.0 < x ? x : 0.0;
}
// std::clamp(v, -cap, cap).
inline double clamp_sym(double v, double cap) {
    return v < -cap ? -cap : (cap < v ? cap : v);
}
// The same in single precision, for the mixed-precision kernel's scalar (portable) path.
inline float positive(float x) {
    return 0.0f < x ? x : 0.0f;
}
inline float clamp_sym(float v, float cap) {
    return v < -cap ? -cap : (cap < v ? cap : v);
}

// The scalar selects of the laws and of pair_math (pair_kernel.hpp; simd.hpp has the lanes' ones).
inline bool less(double a, double b) {
    return a < b;
}
inline bool is_zero(double a) {
    return a == 0;
}
inline double select(bool m, double a, double b) {
    return m ? a : b;
}
// The same in single precision (the mixed-precision portable kernel).
inline bool less(float a, float b) {
    return a < b;
}
inline bool is_zero(float a) {
    return a == 0;
}
inline float select(bool m, float a, float b) {
    return m ? a : b;
}

// a * b + c. With Fma (numerics.fma = true) one fused multiply-add, rounded once (IEEE 754
// fusedMultiplyAdd: std::fma in scalar code, simd::fma in lanes, which round alike, so both
// kernels still give the same bits); without, a product and a sum each rounded, as written.
template <bool Fma, class T>
inline T mul_add(T a, T b, T c) {
    if constexpr (Fma) {
        using std::fma;
        return fma(a, b, c);
    } else {
        return a * b + c;
    }
}
// c + a * b: with Fma fma(a, b, c); without, as written (the sum's operands in this order).
template <bool Fma, class T>
inline T add_mul(T c, T a, T b) {
    if constexpr (Fma) {
        using std::fma;
        return fma(a, b, c);
    } else {
        return c + a * b;
    }
}
// k delta - gamma v_n, the laws' spring minus dashpot: with Fma the spring's product is fused
// with the subtraction (fma(k, delta, -(gamma v_n))); without, as written.
template <bool Fma, class T>
inline T spring_minus_dashpot(T k, T delta, T gamma, T vn) {
    if constexpr (Fma)
        return mul_add<true>(k, delta, -(gamma * vn));
    else
        return k * delta - gamma * vn;
}

// Reading B of MODEL.md (default, "hertz"): Hertz spring with Kuwabara-Kono-type damping,
// F = k delta^(3/2) - gamma v_n delta^(1/2) = sqrt(delta) (k delta - gamma v_n).
struct Hertz {
    double k, gamma;
    static constexpr scene::NormalLaw law = scene::NormalLaw::hertz;
    static constexpr double p = scene::normal_law_row(law).p, q = scene::normal_law_row(law).q;
    template <bool Fma, class T>
    T force(T delta, T vn) const {
        using std::sqrt;
        return positive(sqrt(delta) * spring_minus_dashpot<Fma>(T(k), delta, T(gamma), vn));
    }
    template <class T>
    T operator()(T delta, T vn) const {
        return force<false>(delta, vn);
    }
    // The spring's stiffness dF/d(delta) without its constant factor p: k delta^(p-1) (the
    // Cundall-Strack spring's Mindlin scaling, tangential_spring below).
    template <class T>
    T stiffness(T delta) const {
        using std::sqrt;
        return T(k) * sqrt(delta);
    }
};

// Reading A ("hertz_literal"), the scanned text as written: F = k delta^2 - gamma v_n delta.
struct HertzLiteral {
    double k, gamma;
    static constexpr scene::NormalLaw law = scene::NormalLaw::hertz_literal;
    static constexpr double p = scene::normal_law_row(law).p, q = scene::normal_law_row(law).q;
    template <bool Fma, class T>
    T force(T delta, T vn) const {
        return positive(delta * spring_minus_dashpot<Fma>(T(k), delta, T(gamma), vn));
    }
    template <class T>
    T operator()(T delta, T vn) const {
        return force<false>(delta, vn);
    }
    template <class T>
    T stiffness(T delta) const {  // k delta^(p-1), p = 2
        return T(k) * delta;
    }
};

// Linear spring-dashpot: F = k delta - gamma v_n. Also the wall's normal law (paper's F_wall
// with chi = step function: the dashpot acts while in contact).
struct Linear {
    double k, gamma;
    static constexpr scene::NormalLaw law = scene::NormalLaw::linear;
    static constexpr double p = scene::normal_law_row(law).p, q = scene::normal_law_row(law).q;
    template <bool Fma, class T>
    T force(T delta, T vn) const {
        return positive(spring_minus_dashpot<Fma>(T(k), delta, T(gamma), vn));
    }
    template <class T>
    T operator()(T delta, T vn) const {
        return force<false>(delta, vn);
    }
    template <class T>
    T stiffness(T) const {  // k delta^(p-1), p = 1
        return T(k);
    }
};

// The evaluator of each row of the law table (scene/law_table.hpp), as a type for the dispatch.
template <class Law>
struct LawTag {
    using type = Law;
};
#define GRANFLOW_NORMAL_LAW_MATCHES(name, evaluator, p, q) \
    static_assert(evaluator::law == scene::NormalLaw::name, "the law table names " #evaluator);
GRANFLOW_NORMAL_LAWS(GRANFLOW_NORMAL_LAW_MATCHES)
#undef GRANFLOW_NORMAL_LAW_MATCHES

// f(LawTag<Evaluator>{}) for the evaluator of `law` (the law table's row), picked once by a
// switch made from the table: how the force loop's templates are chosen for a scene's law.
template <class F>
decltype(auto) with_normal_law(scene::NormalLaw law, F&& f) {
    switch (law) {
#define GRANFLOW_NORMAL_LAW_CASE(name, evaluator, p, q) \
    case scene::NormalLaw::name:                        \
        return f(LawTag<evaluator>{});
        GRANFLOW_NORMAL_LAWS(GRANFLOW_NORMAL_LAW_CASE)
#undef GRANFLOW_NORMAL_LAW_CASE
    }
    throw std::invalid_argument("unknown normal law");
}

// The force never turns attractive (max(0, .)): the grains are cohesionless. With the paper's
// constants this moves the restitution of reading B at 1 m/s from 0.827 (MODEL.md, unclipped) to
// 0.829; both are inside the paper's 0.82-0.83.

// Tangential law (paper's F_s, MODEL.md): viscous sliding capped by Coulomb, no spring:
// F_t = -sign(v_s) min(gamma_s |v_s|, mu F_n), along t.
template <class T>
T tangential(T vs, double gamma_s, double mu, T fn) {
    const T visc = T(gamma_s) * vs;
    const T cap = T(mu) * fn;
    return -clamp_sym(visc, cap);
}

// Tangential law "spring" (contact.tangential = "spring"): the Cundall-Strack spring-dashpot with
// history (P. A. Cundall and O. D. L. Strack, Geotechnique 29 (1979) 47-65, eqs. for the shear
// force increment; the form of LAMMPS's pair gran/hertz/history, documentation of pair_style
// granular "hertz/history"). Each contact carries its accumulated tangential displacement xi, a
// scalar along t in 2D (so always on the current tangent line): at each force evaluation
//   xi' = xi + v_s dt,  F_t = -(k_t xi' + gamma_s v_s),
// and when |k_t xi' + gamma_s v_s| > mu F_n the contact slides: the spring is truncated,
//   xi' = (sign(k_t xi' + gamma_s v_s) mu F_n - gamma_s v_s) / k_t,
// so that |F_t| = mu F_n (Cundall-Strack's Coulomb slider; LAMMPS rescales the shear displacement
// the same way). xi' is what the contact stores. The dashpot is the viscous law's gamma_s (a
// force per sliding speed, not scaled with the overlap). k_t follows the normal law's stiffness
// (Mindlin's scaling for Hertz, k_t ~ sqrt(delta), as gran/hertz/history multiplies k_t by
// sqrt(delta R_eff)): k_t = ratio k_n delta^(p-1), ratio = contact.k_t_ratio (default 2/7, the
// LAMMPS documentation's default k_t = 2/7 k_n, as in L. E. Silbert et al., Phys. Rev. E 64 (2001)
// 051302). The history is zero when the contact opens.
//
// spring_update: the stored displacement after this evaluation, from the stored one before.
// Written over the value type as the normal laws are (double, or simd::V8 in the AVX-512 spring
// kernel): the selects are the scalar ternaries, so every lane rounds as the scalar code.
template <class T>
inline T spring_update(T xi, T vs, T dt, T kt, T gs, T cap) {
    const T trial = xi + vs * dt;
    const T f = kt * trial + gs * vs;
    using Mask = decltype(less(f, cap));
    const auto slides = static_cast<Mask>(less(cap, f) | less(f, -cap));  // f > cap || f < -cap
    if (!slides) return trial;  // (no lane slides: the division is not needed)
    return select(slides, (select(less(T(0.0), f), cap, -cap) - gs * vs) / kt, trial);
}
// spring_force: F_t from the stored displacement; the clamp only removes the rounding of the
// truncation (so the cap holds exactly), and the contact list (World::contact_forces) gets the same
// bits from the stored xi as the force loop did.
template <class T>
inline T spring_force(T xi, T vs, T kt, T gs, T cap) {
    return -clamp_sym(kt * xi + gs * vs, cap);
}

// Rolling resistance (contact.rolling = "sds"): the spring-dashpot-slider of LAMMPS's pair_style
// granular "rolling sds" (LAMMPS documentation, pair_style granular, rolling; after S. Luding,
// Granular Matter 10 (2008) 235, and Y. Wang, F. Alonso-Marroquin and W. W. Guo, Particuology 23
// (2015) 49). With the grains' spins Omega = w z and n, t as above, the relative rolling velocity
// v_roll = R_eff (Omega_i - Omega_j) x n is, in 2D, v_r t with the scalar v_r = R_eff (w_i - w_j),
// R_eff = r_i r_j / (r_i + r_j) between grains and r (the grain's radius) at a wall, as LAMMPS's
// fix wall/gran takes it. Each contact stores its rolling displacement xi_r = int v_r dt, a scalar
// along t (as the tangential spring's xi), and the pseudo-force F_r = -(k_roll xi_r +
// gamma_roll v_r) is capped by the slider at |F_r| = mu_roll F_n, F_n the contact's normal force
// (elastic plus damping, >= 0: the force the tangential cap uses), the displacement rescaled to
// the cap as the tangential spring's: the same update as spring_update/spring_force with
// (k_roll, gamma_roll, mu_roll F_n). F_r adds no force: it gives grain i the torque
// tau_i = R_eff (n x F_r) = R_eff F_r and grain j -R_eff F_r. A disk rolling at w on a floor
// (v_r = r w) thus feels a torque of at most mu_roll F_n r against its rolling. (The LAMMPS page
// writes v_roll = -R (Omega_i - Omega_j) x n and F_roll,0 = k_roll xi_roll - gamma_roll v_roll,
// in which its spring and dashpot have opposite signs; here both resist the rolling, as the
// tangential spring-dashpot does. The parameters k_roll, gamma_roll, mu_roll mean the same.)
struct RollingLaw {
    double k = 0, gamma = 0, mu = 0;  // k_roll (N/m), gamma_roll (kg/s), mu_roll
};
// The rolling torques of one contact: on i (+R_eff F_r) and on j (-R_eff F_r); *roll_out gets the
// stored displacement after this evaluation (Update; else roll_in, the stored one). Over the value
// type, as spring_update.
template <bool Update, class T>
inline T rolling_torque(const RollingLaw& law, T reff, T wi, T wj, T fn, T dt, T roll_in,
                        T& roll_out) {
    const T vr = reff * (wi - wj);
    const T cap = T(law.mu) * fn;
    const T k = T(law.k), gamma = T(law.gamma);
    const T s = Update ? spring_update(roll_in, vr, dt, k, gamma, cap) : roll_in;
    roll_out = s;
    return reff * spring_force(s, vr, k, gamma, cap);
}

// Exponents of the law (p of the spring, q of the damping).
void exponents(scene::NormalLaw law, double& p, double& q);

// Duration of an undamped collision F = k delta^p, reduced mass m_eff, impact speed v (analytic):
// delta_max = ((p+1) m v^2 / (2k))^(1/(p+1)) and
// t_c = 2 (delta_max / v) int_0^1 du / sqrt(1 - u^(p+1)) = 2 (delta_max / v) sqrt(pi) Gamma(1+a^-1)
// / Gamma(a^-1 + 1/2), a = p + 1 (energy conservation m v'^2/2 + k delta^(p+1)/(p+1) = m v^2/2;
// Beta-function integral). For p = 3/2 this is the textbook Hertz time 2.9432 delta_max / v
// (Johnson, Contact Mechanics, 11.2).
double collision_time(double p, double k, double m_eff, double v);

// Restitution of a head-on collision with normal force f(delta, v_n) (already clipped at 0), body
// reduced mass m_eff and impact speed v, integrated by classical RK4 with a step of 1/4000 of the
// undamped collision time; independent of the engine's Verlet integrator. Returns |v_out| / v.
template <class Law>
double restitution_rk4(const Law& f, double m_eff, double v, double t_collision);

// Wall damping gamma giving restitution e at impact speed v for a grain of mass m on a linear wall
// of stiffness k, solved by bisection on the monotone e(gamma) (MODEL.md: the paper's own
// gamma_wall cannot be used as written). Throws std::invalid_argument when e is not reachable.
double solve_wall_gamma(double k, double m, double v, double e);

}  // namespace granflow::physics
