#pragma once

// The backward pass over one segment (eqs. 12-17) for the planar UAV, with its structure written
// out: the generic steps of ddp::BackwardSegment (core/ddp/backward_pass.h) for 3 states and
// 1 control, F_x non-zero only in its heading column and F_u only in its heading row, and no
// running state cost. The position's x and y entries travel as pairs in 2-lane vectors (GCC/Clang
// vector extensions: SSE2 on x86-64, NEON on ARM), so that the value function stays in
// registers from step to step; Eigen's 3-vectors compile to loads, stores and shuffles around
// every product. The same arithmetic up to rounding: tests/core/model_hooks_test.cc compares
// whole solves with the generic path.

#include <algorithm>
#include <cstring>

#include "core/ddp/value.h"
#include "core/model_hooks.h"
#include "core/planar_uav.h"
#include "core/problem.h"

// GCC and Clang compile a function for other instructions than the file's (target attribute)
// and tell at run time which ones the CPU has.
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define MSPDDP_FUSED_BACKWARD 1
#else
#define MSPDDP_FUSED_BACKWARD 0
#endif

namespace mspddp {

template <>
struct SegmentBackward<PlanarUav> {
  static constexpr bool kAvailable = true;
  static constexpr bool kTakesPathCost = true;
  static bool Applies(const ddp::ValueExpansion<PlanarUav>& /*value*/) { return true; }

  // The value function's expansion in the state and the segment's duration: s, S (symmetric),
  // the mixed row M, and g, G in the duration.
  struct Value {
    double s0, s1, s2;
    double S00, S01, S02, S11, S12, S22;
    double M0, M1, M2;
    double g, G;
  };

  struct Args {
    int steps;
    double speed_m_s, dt_s, inv_steps;
    double wind_x_m_s, wind_y_m_s;  // F's x and y less these are the air velocity
    double control_weight, regularization;
    double u_min, u_max;
    bool second_order;
    const PlanarUav::Control* us;
    const PlanarUav::State* xdots;    // F(x_k, u_k): (V cos + w_x, V sin + w_y, u / V)
    PlanarUav::Control* ks;           // out: feedforward
    Eigen::Matrix<double, 1, 3>* Ks;  // out: feedback on the state
    PlanarUav::Control* K_thetas;     // out: feedback on the duration
    // A path cost's gradients and Hessians at nodes 1..steps (ddp::SegmentPass), added to step
    // k's Qx and Qxx at node k; null: none (the loop without them).
    const PlanarUav::State* path_gradients;
    const PlanarUav::StateMatrix* path_hessians;
  };

  // The solver's entry (ddp::BackwardSegment): from the value at the segment's end to the value
  // at its start, adding to the predicted merit change. False when a step's control Hessian (plus
  // regularisation) is not positive.
  static bool Run(const Problem<PlanarUav>& problem, const ddp::SegmentPass<PlanarUav>& pass,
                  ddp::ValueExpansion<PlanarUav>* value, ddp::ExpectedDecrease* expected) {
    const Args args{pass.steps,
                    problem.model.speed_m_s,
                    pass.dt_s,
                    pass.inv_steps,
                    problem.model.wind_x_m_s,
                    problem.model.wind_y_m_s,
                    problem.control_weight[0],
                    pass.regularization,
                    problem.control_min[0],
                    problem.control_max[0],
                    pass.second_order,
                    pass.us,
                    pass.xdots,
                    pass.ks,
                    pass.Ks,
                    pass.K_thetas,
                    pass.path_gradients,
                    pass.path_hessians};
    Value packed = Pack(*value);
    if (!Run(args, &packed, &expected->linear, &expected->quadratic)) return false;
    Unpack(packed, value);
    return true;
  }

  static Value Pack(const ddp::ValueExpansion<PlanarUav>& v) {
    return Value{.s0 = v.s[0],
                 .s1 = v.s[1],
                 .s2 = v.s[2],
                 .S00 = v.S(0, 0),
                 .S01 = v.S(0, 1),
                 .S02 = v.S(0, 2),
                 .S11 = v.S(1, 1),
                 .S12 = v.S(1, 2),
                 .S22 = v.S(2, 2),
                 .M0 = v.M[0],
                 .M1 = v.M[1],
                 .M2 = v.M[2],
                 .g = v.g,
                 .G = v.G};
  }
  static void Unpack(const Value& p, ddp::ValueExpansion<PlanarUav>* v) {
    v->s << p.s0, p.s1, p.s2;
    v->S << p.S00, p.S01, p.S02, p.S01, p.S11, p.S12, p.S02, p.S12, p.S22;
    v->M << p.M0, p.M1, p.M2;
    v->g = p.g;
    v->G = p.G;
  }

  // The same on the loop's own arguments.
  static bool Run(const Args& args, Value* value, double* expected_linear,
                  double* expected_quadratic) {
    static const Isa isa = BestIsa();
    return RunWith(isa, args, value, expected_linear, expected_quadratic);
  }

  // The builds of the loop: the baseline (x86-64's SSE2) and, on x86-64 CPUs that have them, the
  // same code compiled with fused multiply-adds and three-operand instructions, with 16 or
  // (AVX-512) 32 vector registers: fewer instructions and fewer spills (the gain is in
  // docs/performance.md).
  enum class Isa { kBaseline, kAvx2Fma, kAvx512Fma };
  static bool Supports(Isa isa) {
    switch (isa) {
      case Isa::kBaseline:
        return true;
#if MSPDDP_FUSED_BACKWARD
      case Isa::kAvx2Fma:
        return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
      case Isa::kAvx512Fma:
        return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
               __builtin_cpu_supports("fma");
#endif
      default:
        return false;
    }
  }
  static Isa BestIsa() {
    for (Isa isa : {Isa::kAvx512Fma, Isa::kAvx2Fma}) {
      if (Supports(isa)) return isa;
    }
    return Isa::kBaseline;
  }

  // Run with the given build (one that Supports). The builds agree up to rounding
  // (tests/core/model_hooks_test.cc).
  static bool RunWith(Isa isa, const Args& args, Value* value, double* expected_linear,
                      double* expected_quadratic) {
    const bool second = args.second_order, path = args.path_gradients != nullptr;
    if (second) {
      return path ? RunBuild<true, true>(isa, args, value, expected_linear, expected_quadratic)
                  : RunBuild<true, false>(isa, args, value, expected_linear, expected_quadratic);
    }
    return path ? RunBuild<false, true>(isa, args, value, expected_linear, expected_quadratic)
                : RunBuild<false, false>(isa, args, value, expected_linear, expected_quadratic);
  }

 private:
  using Pair = double __attribute__((vector_size(16)));  // (x, y) entries

  static Pair Load(const double* p) {
    Pair v;
    std::memcpy(&v, p, sizeof v);
    return v;
  }
  static void Store(double* p, Pair v) { std::memcpy(p, &v, sizeof v); }
  static double Sum(Pair v) { return v[0] + v[1]; }

  template <bool kSecondOrder, bool kPathCost>
  static bool RunBuild(Isa isa, const Args& args, Value* value, double* expected_linear,
                       double* expected_quadratic) {
    switch (isa) {
#if MSPDDP_FUSED_BACKWARD
      case Isa::kAvx512Fma:
        return Avx512Loop<kSecondOrder, kPathCost>(args, value, expected_linear,
                                                   expected_quadratic);
      case Isa::kAvx2Fma:
        return Avx2Loop<kSecondOrder, kPathCost>(args, value, expected_linear, expected_quadratic);
#endif
      default:
        return LoopBody<kSecondOrder, kPathCost>(args, value, expected_linear, expected_quadratic);
    }
  }
#if MSPDDP_FUSED_BACKWARD
  template <bool kSecondOrder, bool kPathCost>
  [[gnu::target("avx2,fma")]] static bool Avx2Loop(const Args& args, Value* value,
                                                   double* expected_linear,
                                                   double* expected_quadratic) {
    return LoopBody<kSecondOrder, kPathCost>(args, value, expected_linear, expected_quadratic);
  }
  template <bool kSecondOrder, bool kPathCost>
  [[gnu::target("avx512f,avx512vl,fma")]] static bool Avx512Loop(const Args& args, Value* value,
                                                                 double* expected_linear,
                                                                 double* expected_quadratic) {
    return LoopBody<kSecondOrder, kPathCost>(args, value, expected_linear, expected_quadratic);
  }
#endif
  // Inlined into each build above, so that it is compiled for that build's instructions.
  template <bool kSecondOrder, bool kPathCost>
  [[gnu::always_inline]] static inline bool LoopBody(const Args& args, Value* value,
                                                     double* expected_linear,
                                                     double* expected_quadratic);
};

template <bool kSecondOrder, bool kPathCost>
inline bool SegmentBackward<PlanarUav>::LoopBody(const Args& args, Value* value,
                                                 double* expected_linear,
                                                 double* expected_quadratic) {
  const double dt = args.dt_s, n_inv = args.inv_steps, R = args.control_weight;
  const double rho = args.regularization, u_min = args.u_min, u_max = args.u_max;
  const double b = dt / args.speed_m_s;  // beta's heading entry
  const double luu = R * dt, fu_n = n_inv / args.speed_m_s, theta_inv = n_inv / dt;
  const double b2 = b * b, luu_rho = luu + rho;
  const PlanarUav::Control* __restrict us = args.us;
  const PlanarUav::State* __restrict xdots = args.xdots;
  const Pair wind = {args.wind_x_m_s, args.wind_y_m_s};
  PlanarUav::Control* __restrict ks = args.ks;
  Eigen::Matrix<double, 1, 3>* __restrict Ks = args.Ks;
  PlanarUav::Control* __restrict K_thetas = args.K_thetas;
  const PlanarUav::State* __restrict path_gradients = args.path_gradients;
  const PlanarUav::StateMatrix* __restrict path_hessians = args.path_hessians;
  const Value& in = *value;
  // S's columns 0 and 1 and column 2's position part as pairs, S22 alone; likewise s and M.
  Pair sxy = {in.s0, in.s1}, col0 = {in.S00, in.S01}, col1 = {in.S01, in.S11};
  Pair c2 = {in.S02, in.S12}, Mxy = {in.M0, in.M1};
  double s2 = in.s2, S22 = in.S22, M2 = in.M2, g = in.g, G = in.G;
  double e_lin = *expected_linear, e_quad = *expected_quadratic;
  for (int k = args.steps - 1; k >= 0; --k) {
    const Pair vxy = Load(xdots[k].data());
    const Pair air = vxy - wind;  // (V cos, V sin)
    const double u = us[k][0];
    const Pair p = Pair{-air[1], air[0]} * dt;  // Phi = I + p e_psi^T
    const Pair gxy = vxy * n_inv;               // gamma = d x_{k+1} / d theta
    const double g2 = xdots[k][2] * n_inv;
    const double Ru = R * u;

    // The expansion of the step's cost-to-go (eqs. 12-14).
    const Pair sb = c2 * b;  // S beta
    const double sb2 = S22 * b;
    const Pair sg = col0 * gxy[0] + col1 * gxy[1] + c2 * g2;  // S gamma
    const double sg2 = Sum(c2 * gxy) + S22 * g2;
    const Pair sgm = sg + Mxy;
    const double sgm2 = sg2 + M2;
    const double p_s = Sum(p * sxy);
    const double Qx2 = s2 + p_s;
    const double Qu = Ru * dt + b * s2;
    const Pair w = col0 * p[0] + col1 * p[1];  // S p: Phi^T S Phi = S + w e^T + e w^T + ...
    const double w2 = Sum(p * c2);
    const Pair Qc2 = c2 + w;
    double Q22 = (S22 + w2) + (w2 + Sum(p * w));
    const double Quu = luu + b2 * S22;
    const double Qux2 = sb2 + Sum(p * sb);
    double Qxt2 = sgm2 + Sum(p * sgm);
    double Qut = Ru * n_inv + b * sgm2;
    const double Qtt = G + (Sum(gxy * sg) + g2 * sg2) + 2.0 * (Sum(Mxy * gxy) + M2 * g2);
    const double Qt = 0.5 * u * Ru * n_inv + (Sum(gxy * sxy) + g2 * s2) + g;
    if constexpr (kSecondOrder) {
      // lambda^T d2f with lambda = s: d2F/dpsi2 = -(V cos, V sin, 0) and d2F/dpsi dtheta = F_x/N,
      // whose products with s are multiples of p's (p = F_x's heading column times dt).
      Q22 -= dt * Sum(sxy * air);
      Qxt2 += p_s * theta_inv;
      Qut += fu_n * s2;
    }

    // The control's box QP in one dimension: the clamped minimiser, and no feedback where it is
    // clamped (H_F^-1 = 0). Whether it is, is read off before the division, so that the next
    // step's chain (S22 -> H -> 1/H -> S22) does not wait on the clamp.
    const double H = luu_rho + b2 * S22;  // Quu + rho, in two operations from S22
    if (!(H > 0.0)) return false;
    const double lo = u_min - u, hi = u_max - u;
    const bool clamped = -Qu < lo * H || -Qu > hi * H;  // -Qu / H outside [lo, hi]
    const double inv_h = 1.0 / H;
    const double kff = std::clamp(-Qu * inv_h, lo, hi);
    const double free_inv = clamped ? 0.0 : inv_h;
    ks[k][0] = kff;
    Store(Ks[k].data(), sb * -free_inv);  // K = -H_F^-1 Qux
    Ks[k][2] = -free_inv * Qux2;
    K_thetas[k][0] = -free_inv * Qut;
    const double Quu_kff = Quu * kff;
    e_lin += kff * Qu;
    e_quad += 0.5 * kff * Quu_kff;

    // The value update (see BackwardSegment) with K = -H_F^-1 Qux and K_theta = -H_F^-1 Qutheta
    // substituted: S = Qxx - (C H_F^-2) Qux^T Qux with C = Quu + 2 rho, plus rho; s = Qx + Qux^T
    // kappa with kappa = kff - H_F^-1 (Quu kff + Qu); M, g and G likewise.
    // A path cost at node k adds to Qx and Qxx alone (not Qu, Qux or the duration's terms): to
    // s's and S's first terms below. Node 0 is the segment's fixed start.
    Pair Qx_xy = sxy, Q0 = col0, Q1 = col1, Q2 = Qc2;
    double Qx2_all = Qx2;
    if constexpr (kPathCost) {
      if (k > 0) {
        const double* pg = path_gradients[k - 1].data();
        const double* ph = path_hessians[k - 1].data();  // column-major, symmetric
        Qx_xy += Load(pg);
        Qx2_all += pg[2];
        Q0 += Load(ph);
        Q1 += Load(ph + 3);
        Q2 += Load(ph + 6);
        Q22 += ph[8];
      }
    }
    const double C = Quu + 2.0 * rho;
    const double f2 = free_inv * free_inv;
    const double kappa = kff - free_inv * (Quu_kff + Qu);
    const double C_Qux2 = C * Qux2, C_Qut = C * Qut;
    sxy = Qx_xy + sb * kappa;
    s2 = Qx2_all + Qux2 * kappa;
    col0 = Q0 - f2 * (sb * (C * sb[0])) + Pair{rho, 0.0};
    col1 = Pair{col0[1], (Q1[1] - f2 * (C * sb[1] * sb[1])) + rho};  // S01 once: symmetric
    c2 = Q2 - f2 * (sb * C_Qux2);
    S22 = (Q22 + rho) - f2 * (C_Qux2 * Qux2);
    Mxy = sgm - f2 * (sb * C_Qut);
    M2 = Qxt2 - f2 * (C_Qux2 * Qut);
    g = Qt + Qut * kappa;
    G = Qtt - f2 * (C_Qut * Qut);
  }
  *value = {sxy[0], sxy[1], s2,     col0[0], col0[1], c2[0], col1[1],
            c2[1],  S22,    Mxy[0], Mxy[1],  M2,      g,     G};
  *expected_linear = e_lin;
  *expected_quadratic = e_quad;
  return true;
}

}  // namespace mspddp
