// Every tissue law against a stress worked out by hand from its published
// strain-energy function (seed paper, Methods, and its parameter table;
// Guccione as in Land et al. 2015), not from the code's own derivatives
// (material_derivatives checks those). The constants are typed in again
// here from the paper's table, so the presets are pinned as well.
//
// Hand derivation. All deformations have, in the fibre frame (f, s, n),
//   F = [[x, g, 0], [0, y, 0], [0, 0, z]]:
// uniaxial (x = l, y = z = l^{-1/2}, or plain y = z = 1), equibiaxial
// (x = y = l, z = l^{-2}), simple shear F = I + g f (x) s (x = y = z = 1),
// and uniaxial stretch with shear (x = l, y = z = l^{-1/2}, g != 0).
// Then C = F^T F has C11 = x^2, C12 = x g, C22 = g^2 + y^2, C33 = z^2, J = x y
// z, I1 = tr C, C^{-1} = [[C22, -C12], [-C12, C11]] / (C11 C22 - C12^2) (+
// 1/C33), I4f = C11, I4s = C22, I8fs = C12, I4 of e = (c, s) is c^2 C11 + 2 c s
// C12 + s^2 C22. S = 2 dW/dC = sum_k 2 dW/dI_k dI_k/dC with
//   dI1bar/dC = J^{-2/3} (I - I1/3 C^{-1})   (I1bar = J^{-2/3} I1, modified),
//   dI4/dC = e (x) e,  dI8fs/dC = (f (x) s + s (x) f)/2,
//   a W(Cbar) with Sbar = dW/dEbar:  S = J^{-2/3} (Sbar - (Sbar : C)/3 C^{-1}),
//   U(J) = beta (J ln J - J + 1):  S_vol = U'(J) J C^{-1} = beta J ln J C^{-1},
// and P = F S: P11 = x S11 + g S12, P12 = x S12 + g S22, P21 = y S12,
// P22 = y S22, P33 = z S33. The laws' dW/dI are written out in hand_stress().
// A rotated case checks P(R F R^T; R f, R s, R n) = R P(F; f, s, n) R^T.
//
// Tolerance 1e-12 (relative, Frobenius norm of P): both sides are closed forms
// in double precision; the code's forward AD applies the chain rule to its
// operations exactly, so the two differ only by round-off, a few ulps times
// the condition of the exponentials (exponents up to ~17 here): ~1e-14. A
// wrong constant, term or frame gives differences of 1e-8 (theta_f = 1e-4 of
// the pulmonary valve) to O(1). The isochoric cases use beta = 0: with J = 1
// only up to rounding, beta ln J would be ~1e-16 beta = 4e-9 Pa, above 1e-12
// of the softest law's stress; U(J) is checked at J = 1.1.
#include <ifed/structure/material.h>

#include "../tests.h"

using namespace dealii;
using namespace ifed::structure;

namespace
{
  constexpr double kPa = 1e3, beta_paper = 4.0e4 * kPa; // the paper's beta_s

  /** One row of the paper's table (kPa, rad), typed in from the paper. */
  struct Row
  {
    const char *preset; // "none": a law without a preset
    Law         law;
    bool        tension_only;
    double a, b, a_f, b_f, kappa_f, theta_f, a_s, b_s, kappa_s, a_fs, b_fs, b_t,
      lambda;
  };

  // clang-format off
  const Row table[] = {
    //                                                             a     b      a_f    b_f   kappa_f theta_f a_s  b_s  kappa_s a_fs b_fs b_t lambda
    {"ventricles", Law::holzapfel_ogden, false,                 0.4, 6.55,  3.05, 29.05, 0.08, 0, 1.25, 36.65, 0.09, 0.15, 6.28, 0, 0},
    {"atria", Law::augustin, false,                             2.92, 5.6, 11.84, 17.95, 0.17, 0, 0, 0, 0, 0, 0, 0, 0},
    {"aortic_valve", Law::hgo_murdock, true,                    0.172, 25.24, 10.2, 384.6, 0, 0.1055, 0, 0, 0, 0, 0, 0, 0},
    {"mitral_anterior", Law::hgo_murdock, true,                 0.398, 14.91, 11.1, 104.9, 0, 0.7746, 0, 0, 0, 0, 0, 0, 0},
    {"mitral_posterior", Law::hgo_murdock, true,                0.24, 15.63, 2.462, 84.1, 0, 0.0, 0, 0, 0, 0, 0, 0, 0},
    {"pulmonary_valve", Law::hgo_murdock, true,                 0.2135, 11.14, 0.9634, 49.66, 0, 0.0001, 0, 0, 0, 0, 0, 0, 0},
    {"tricuspid_valve", Law::hgo_murdock, true,                 0.1502, 15.23, 0.3157, 40.73, 0, 0.0058, 0, 0, 0, 0, 0, 0, 0},
    {"chordae_mitral_anterior_basal", Law::chordae, true,       5.718e3, 0, 2.26e5, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0},
    {"chordae_mitral_anterior_marginal", Law::chordae, true,    1.619e4, 0, 1.679e5, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0},
    {"chordae_mitral_anterior_strut", Law::chordae, true,       1.0e3, 0, 2.652e5, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0},
    {"chordae_mitral_posterior_basal", Law::chordae, true,      4.796e3, 0, 1.904e5, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0},
    {"chordae_mitral_posterior_marginal", Law::chordae, true,   1.105e4, 0, 3.177e5, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0},
    {"chordae_tricuspid", Law::chordae, true,                   4.091e4, 0, 1.66e5, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0},
    {"aorta", Law::neo_hookean, false,                          1.2e2, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0},
    {"vena_cava", Law::neo_hookean, false,                      1.43e2, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0},
    {"pulmonary_artery", Law::neo_hookean, false,               1.0e2, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0},
    {"pulmonary_veins", Law::neo_hookean, false,                1.43e2, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0},
    // Land et al. 2015: C (here a), b_f, b_t, b_fs
    {"land_transversely_isotropic", Law::guccione, false,       2.0, 0, 0, 8.0, 0, 0, 0, 0, 0, 0, 4.0, 2.0, 0},
    {"land_isotropic", Law::guccione, false,                    10.0, 0, 0, 1.0, 0, 0, 0, 0, 0, 0, 1.0, 1.0, 0},
    // no preset: St Venant-Kirchhoff mu = 0.5 MPa, lambda = 2 MPa (Turek-Hron CSM); Peskin's fibres
    {"none", Law::st_venant_kirchhoff, false,                   500, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 2000},
    {"none", Law::linear_fibres, false,                         10, 0, 50, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0},
  };
  // clang-format on

  /** F = [[x, g, 0], [0, y, 0], [0, 0, z]] in the (f, s, n) frame. */
  struct Deformation
  {
    double x, g, y, z;
  };

  Tensor<2, 3>
  matrix(const Deformation &d)
  {
    return Tensor<2, 3>({{d.x, d.g, 0}, {0, d.y, 0}, {0, 0, d.z}});
  }

  /** The hand-derived P of law @p m at @p d, in the (f, s, n) frame (Pa). */
  Tensor<2, 3>
  hand_stress(const Row &m, const double beta, const Deformation &d)
  {
    const double x = d.x, g = d.g, y = d.y, z = d.z;
    const double C11 = x * x, C12 = x * g, C22 = g * g + y * y, C33 = z * z;
    const double J = x * y * z, I1 = C11 + C22 + C33, D = C11 * C22 - C12 * C12;
    const double Ci11 = C22 / D, Ci12 = -C12 / D, Ci22 = C11 / D,
                 Ci33 = 1 / C33;
    const double Jm23 = std::pow(J, -2.0 / 3.0), I1b = Jm23 * I1;
    const double a = m.a * kPa, a_f = m.a_f * kPa, a_s = m.a_s * kPa,
                 a_fs = m.a_fs * kPa;
    double S11 = 0, S12 = 0, S22 = 0, S33 = 0; // S = 2 dW/dC, symmetric

    // the isochoric projection of Sbar = [[b11, b12, 0], [b12, b22, 0], [0, 0,
    // b33]]
    const auto isochoric = [&](const double b11,
                               const double b12,
                               const double b22,
                               const double b33) {
      const double SC = b11 * C11 + 2 * b12 * C12 + b22 * C22 + b33 * C33;
      S11 += Jm23 * (b11 - SC / 3 * Ci11);
      S12 += Jm23 * (b12 - SC / 3 * Ci12);
      S22 += Jm23 * (b22 - SC / 3 * Ci22);
      S33 += Jm23 * (b33 - SC / 3 * Ci33);
    };
    // I4* = max(I4, 1) for tension-only fibres (dI4*/dI4 = 0 when I4 < 1)
    const auto star = [&](const double I4) {
      return m.tension_only ? std::max(I4, 1.0) : I4;
    };
    const auto engaged = [&](const double I4) {
      return m.tension_only && I4 < 1 ? 0.0 : 1.0;
    };

    switch (m.law)
      {
        case Law::neo_hookean: // W = a/2 (I1bar - 3): dW/dI1bar = a/2
          isochoric(a, 0, a, a);
          break;
        case Law::chordae: // W = a/2 (I1bar - 3) + a_f/3 (I4f* - 1)^3: dW/dI4f
                           // = a_f (I4f* - 1)^2
          isochoric(a, 0, a, a);
          S11 += 2 * a_f * std::pow(star(C11) - 1, 2) * engaged(C11);
          break;
        case Law::holzapfel_ogden:
        case Law::augustin:
          {
            // W = a/(2b) (exp(b (I1bar - 3)) - 1) + sum_i a_i/(2 b_i) (exp(b_i
            // E_i^2) - 1)
            //     [+ a_fs/(2 b_fs) (exp(b_fs I8fs^2) - 1)], E_i = kappa_i I1bar
            //     + (1 - 3 kappa_i) I4i - 1
            // (i = f for augustin, f and s for holzapfel_ogden), so with w_i =
            // a_i E_i exp(b_i E_i^2): dW/dI1bar = a/2 exp(b (I1bar - 3)) +
            // sum_i kappa_i w_i, dW/dI4i = (1 - 3 kappa_i) w_i, dW/dI8fs = a_fs
            // I8fs exp(b_fs I8fs^2)
            double       W1 = a / 2 * std::exp(m.b * (I1b - 3));
            const double Ef =
              m.kappa_f * I1b + (1 - 3 * m.kappa_f) * star(C11) - 1;
            const double wf = a_f * Ef * std::exp(m.b_f * Ef * Ef);
            W1 += m.kappa_f * wf;
            S11 += 2 * (1 - 3 * m.kappa_f) * wf * engaged(C11);
            if (m.law == Law::holzapfel_ogden)
              {
                const double Es =
                  m.kappa_s * I1b + (1 - 3 * m.kappa_s) * star(C22) - 1;
                const double ws = a_s * Es * std::exp(m.b_s * Es * Es);
                W1 += m.kappa_s * ws;
                S22 += 2 * (1 - 3 * m.kappa_s) * ws * engaged(C22);
                S12 += a_fs * C12 * std::exp(m.b_fs * C12 * C12);
              }
            isochoric(2 * W1, 0, 2 * W1, 2 * W1);
            break;
          }
        case Law::hgo_murdock:
          {
            // W = a (exp(b (I1bar - 3)) - 1) + a_f/(2 b_f) sum_{+,-} (exp(b_f
            // (I4* - 1)^2) - 1), e+- = cos(theta) f +- sin(theta) s: dW/dI1bar
            // = a b exp(b (I1bar - 3)), dW/dI4+- = a_f (I4+- - 1) exp(b_f (I4+-
            // - 1)^2) if I4+- > 1, else 0
            const double W1 = m.a * kPa * m.b * std::exp(m.b * (I1b - 3));
            isochoric(2 * W1, 0, 2 * W1, 2 * W1);
            const double c = std::cos(m.theta_f), s = std::sin(m.theta_f);
            for (const double sign : {1.0, -1.0})
              {
                const double I4 =
                  c * c * C11 + 2 * sign * c * s * C12 + s * s * C22;
                const double w = a_f * (star(I4) - 1) *
                                 std::exp(m.b_f * std::pow(star(I4) - 1, 2)) *
                                 engaged(I4);
                S11 += 2 * w * c * c;
                S12 += 2 * w * sign * c * s;
                S22 += 2 * w * s * s;
              }
            break;
          }
        case Law::guccione:
          {
            // W = C/2 (exp(Q) - 1), Ebar = (J^{-2/3} C - I)/2 (here Ebar13 =
            // Ebar23 = 0), Q = b_f E11^2 + b_t (E22^2 + E33^2 + 2 E23^2) + 2
            // b_fs (E12^2 + E13^2): Sbar = dW/dEbar = C exp(Q) (b_f E11, b_fs
            // E12, b_t E22, b_t E33)
            const double E11 = (Jm23 * C11 - 1) / 2, E12 = Jm23 * C12 / 2;
            const double E22 = (Jm23 * C22 - 1) / 2, E33 = (Jm23 * C33 - 1) / 2;
            const double Q = m.b_f * E11 * E11 +
                             m.b_t * (E22 * E22 + E33 * E33) +
                             2 * m.b_fs * E12 * E12;
            const double ae = a * std::exp(Q);
            isochoric(ae * m.b_f * E11,
                      ae * m.b_fs * E12,
                      ae * m.b_t * E22,
                      ae * m.b_t * E33);
            break;
          }
        case Law::linear_fibres: // W = a/2 (I1 - 3) + a_f/2 (I4f - 1),
                                 // unmodified: S = a I + a_f f (x) f
          S11 += a + a_f;
          S22 += a;
          S33 += a;
          break;
        case Law::st_venant_kirchhoff:
          {
            // W = mu tr(E^2) + lambda/2 (tr E)^2, E = (C - I)/2: S = lambda
            // tr(E) I + 2 mu E
            const double lam = m.lambda * kPa, trE = (C11 + C22 + C33 - 3) / 2;
            S11 += lam * trE + a * (C11 - 1);
            S12 += a * C12;
            S22 += lam * trE + a * (C22 - 1);
            S33 += lam * trE + a * (C33 - 1);
            break;
          }
      }
    // U(J) = beta (J ln J - J + 1): U' = beta ln J, S_vol = U' J C^{-1}
    const double u = beta * std::log(J) * J;
    S11 += u * Ci11;
    S12 += u * Ci12;
    S22 += u * Ci22;
    S33 += u * Ci33;

    Tensor<2, 3> P;
    P[0][0] = x * S11 + g * S12;
    P[0][1] = x * S12 + g * S22;
    P[1][0] = y * S12;
    P[1][1] = y * S22;
    P[2][2] = z * S33;
    return P;
  }

  std::string
  label(const Row &row)
  {
    return std::string(row.preset) == "none" ? "no preset" : row.preset;
  }

  /** The code's parameters for @p row (its preset, or the row itself). */
  MaterialParameters
  code_parameters(const Row &row)
  {
    MaterialParameters p;
    if (std::string(row.preset) != "none")
      {
        Material::apply_preset(row.preset, p);
        return p;
      }
    p.law      = row.law;
    p.law_name = row.law == Law::st_venant_kirchhoff ? "st_venant_kirchhoff"
                                                     : "linear_fibres";
    p.a        = row.a * kPa;
    p.a_f      = row.a_f * kPa;
    p.lambda   = row.lambda * kPa;
    p.beta     = 0;
    return p;
  }

  /**
   * |P_code - P_hand| / |P_hand| at @p d in the frame R e_i (the code gets
   * R F R^T and the rotated frame; the hand value R P R^T). @p shown is the
   * hand P_ij in the frame basis.
   */
  double
  relative_error(const Material     &mat,
                 const Row          &row,
                 const double        beta,
                 const Deformation  &d,
                 const Tensor<2, 3> &R,
                 const unsigned int  i,
                 const unsigned int  j,
                 double             &shown)
  {
    const Tensor<2, 3> F = matrix(d);
    FibreFrame         frame;
    for (unsigned int k = 0; k < 3; ++k)
      {
        frame.f[k] = R[k][0];
        frame.s[k] = R[k][1];
        frame.n[k] = R[k][2];
      }
    const Tensor<2, 3> P_hand = hand_stress(row, beta, d);
    const Tensor<2, 3> P_code = mat.stress(R * F * transpose(R), frame, 0, 0);
    shown                     = P_hand[i][j];
    return (P_code - R * P_hand * transpose(R)).norm() / P_hand.norm();
  }
} // namespace

int
main()
{
  ifed_tests::initlog();
  const double       l = 1.1, gamma = 0.2, tol = 1e-12;
  const Tensor<2, 3> I = unit_symmetric_tensor<3>();
  // a rotation that mixes all three axes: R = R_z(0.5) R_y(0.3)
  const double cz = std::cos(0.5), sz = std::sin(0.5), cy = std::cos(0.3),
               sy      = std::sin(0.3);
  const Tensor<2, 3> R = Tensor<2, 3>({{cz, -sz, 0}, {sz, cz, 0}, {0, 0, 1}}) *
                         Tensor<2, 3>({{cy, 0, sy}, {0, 1, 0}, {-sy, 0, cy}});

  const Deformation uniaxial{l,
                             0,
                             1 / std::sqrt(l),
                             1 / std::sqrt(l)}, // isochoric
    plain{l, 0, 1, 1},                          // J = 1.1
    equibiaxial{l, 0, l, 1 / (l * l)}, shear{1, gamma, 1, 1},
    compressed{0.9, 0, 0.9, 1 / 0.81}, // I4 = 0.81 along f, s and e+-
    mixed{l,
          gamma,
          1 / std::sqrt(l),
          1 / std::sqrt(l)}; // I4f = 1.21, I8fs = 0.22

  // 1. Every preset (the paper's table): isochoric uniaxial fibre stretch 1.1,
  // and fibres compressed to 0.9 (equibiaxially, isochoric): the tension-only
  // laws (valves, chordae) then carry exactly their isotropic stress, the
  // myocardium's fibres (tension_only = false in the paper's models) bear it.
  for (const Row &row : table)
    {
      const MaterialParameters p = code_parameters(row);
      MaterialParameters       q = p;
      q.beta                     = 0;
      const Material mat(q);
      double         P11, P11c;
      const double   e1 = relative_error(mat, row, 0, uniaxial, I, 0, 0, P11);
      const double e2 = relative_error(mat, row, 0, compressed, I, 0, 0, P11c);
      deallog << label(row) << " (" << p.law_name
              << ") uniaxial fibre 1.1: P11 hand " << P11
              << " Pa; fibres compressed 0.9"
              << (row.tension_only ? " (fibre stress absent)" : "")
              << ": P11 hand " << P11c << " Pa; hand = code to 1e-12 "
              << ifed_tests::yes(e1 < tol && e2 < tol && p.law == row.law)
              << std::endl;
      if (!(e1 < tol && e2 < tol))
        deallog << "  relative errors " << e1 << ' ' << e2 << std::endl;
    }

  // 2. One preset per law at the other deformations: plain uniaxial (J = 1.1:
  // the J^{-2/3} of the modified invariant), the same with U(J) and the
  // paper's beta_s, equibiaxial, simple shear F = I + 0.2 f (x) s, and
  // F = [[1.1, 0.2, 0], [0, 1.1^{-1/2}, 0], [0, 0, 1.1^{-1/2}]] in a rotated
  // frame (every fibre family stretched: a law that ignores the frame fails
  // there).
  for (const char *name : {"aorta",
                           "ventricles",
                           "atria",
                           "mitral_anterior",
                           "chordae_tricuspid",
                           "land_transversely_isotropic",
                           "st_venant_kirchhoff",
                           "linear_fibres"})
    {
      const Row *row = nullptr;
      for (const Row &r : table)
        if (std::string(r.preset) == name ||
            (std::string(r.preset) == "none" &&
             code_parameters(r).law_name == name))
          row = &r;
      const MaterialParameters p = code_parameters(*row);
      MaterialParameters       q = p;
      q.beta                     = 0;
      const Material mat(q);
      const auto     line = [&](const std::string  &what,
                            const Material     &m,
                            const double        beta,
                            const Deformation  &d,
                            const Tensor<2, 3> &rotation,
                            const unsigned int  i,
                            const unsigned int  j,
                            const std::string  &entry) {
        double       v;
        const double e = relative_error(m, *row, beta, d, rotation, i, j, v);
        deallog << p.law_name << " (" << label(*row) << ") " << what << ": "
                << entry << " hand " << v << " Pa, P hand = code to 1e-12 "
                << ifed_tests::yes(e < tol) << std::endl;
        if (!(e < tol))
          deallog << "  relative error " << e << std::endl;
      };
      line("plain uniaxial 1.1, J = 1.1", mat, 0, plain, I, 0, 0, "P11");
      if (row->law !=
          Law::st_venant_kirchhoff) // its bulk response is lambda's, beta = 0
        {
          // the preset's default beta; linear_fibres has no preset, Beta is
          // ours to set
          MaterialParameters pu = p;
          if (row->law == Law::linear_fibres)
            pu.beta = beta_paper;
          line("plain uniaxial 1.1 with U(J), beta = 4e4 kPa",
               Material(pu),
               beta_paper,
               plain,
               I,
               1,
               1,
               "P22");
        }
      line("equibiaxial 1.1", mat, 0, equibiaxial, I, 0, 0, "P11");
      line("simple shear 0.2", mat, 0, shear, I, 0, 1, "P_fs");
      line("stretch 1.1 + shear 0.2, rotated frame",
           mat,
           0,
           mixed,
           R,
           0,
           0,
           "P_ff");
    }

  // 3. Fully reduced textbook forms, independent of hand_stress() above
  // (F diagonal or simple shear, f = e1), against the code's P entry.
  const auto reduced =
    [&](const std::string &what, const double hand, const double code) {
      deallog << "reduced form " << what << " = " << hand
              << " Pa, code to 1e-12 "
              << ifed_tests::yes(std::abs(code - hand) < tol * std::abs(hand))
              << std::endl;
    };
  FibreFrame e;
  e.f                 = Tensor<1, 3>({1, 0, 0});
  e.s                 = Tensor<1, 3>({0, 1, 0});
  e.n                 = Tensor<1, 3>({0, 0, 1});
  const auto diagonal = [](const double x, const double y, const double z) {
    return matrix({x, 0, y, z});
  };
  const auto material = [&](const char *preset, const double beta) {
    MaterialParameters p;
    Material::apply_preset(preset, p);
    p.beta = beta;
    return Material(p);
  };
  {
    // neo-Hookean, J = 1, I1 = l^2 + 2/l: P11 = a (l - I1/(3 l)) = 2/3 a (l -
    // l^{-2})
    const double a = 120 * kPa, s = 1 / std::sqrt(l);
    reduced("neo_hookean (aorta) uniaxial 1.1: P11 = 2/3 a (l - l^-2)",
            2.0 / 3.0 * a * (l - 1 / (l * l)),
            material("aorta", 0).stress(diagonal(l, s, s), e, 0, 0)[0][0]);
    // simple shear: P = a (F - I1/3 F^{-T}), F^{-T}_12 = 0: P12 = a gamma
    reduced("neo_hookean (aorta) simple shear 0.2: P12 = a gamma",
            a * gamma,
            material("aorta", 0).stress(matrix(shear), e, 0, 0)[0][1]);
    // with U(J) at F = diag(l, 1, 1): I1bar = l^{-2/3} (l^2 + 2), and
    // P22 = a l^{-2/3} (1 - (l^2 + 2)/3) + beta J ln J / F22 = ... + beta l ln
    // l
    reduced(
      "neo_hookean (aorta) plain uniaxial 1.1: P22 = a l^-2/3 (1 - (l^2+2)/3) "
      "+ beta l ln l",
      a * std::pow(l, -2.0 / 3.0) * (1 - (l * l + 2) / 3) +
        beta_paper * l * std::log(l),
      material("aorta", beta_paper).stress(diagonal(l, 1, 1), e, 0, 0)[1][1]);
  }
  {
    // HGO, theta = 0 (both families along f, I4 = l^2), J = 1:
    // P11 = 2/3 2 a b exp(b (I1 - 3)) (l - l^{-2}) + 2 * 2 a_f (l^2 - 1)
    // exp(b_f (l^2 - 1)^2) l
    const double a = 0.24 * kPa, b = 15.63, a_f = 2.462 * kPa, b_f = 84.1,
                 s  = 1 / std::sqrt(l);
    const double I1 = l * l + 2 / l, I4 = l * l;
    reduced(
      "hgo_murdock (mitral_posterior) uniaxial 1.1: P11 = 4/3 a b e^(b (I1-3)) "
      "(l - l^-2) + 4 a_f (I4-1) "
      "e^(b_f (I4-1)^2) l",
      4.0 / 3.0 * a * b * std::exp(b * (I1 - 3)) * (l - 1 / (l * l)) +
        4 * a_f * (I4 - 1) * std::exp(b_f * (I4 - 1) * (I4 - 1)) * l,
      material("mitral_posterior", 0).stress(diagonal(l, s, s), e, 0, 0)[0][0]);
    // compressed along f (I4 = 0.81 < 1): the fibres are absent, P11 = 2/3 2 a
    // b exp(b (I1 - 3)) (k - k^{-2})
    const double k = 0.9, I1c = k * k + 2 / k, r = 1 / std::sqrt(k);
    reduced(
      "hgo_murdock (mitral_posterior) uniaxial 0.9, fibres compressed: P11 = "
      "4/3 a b e^(b (I1-3)) (k - k^-2)",
      4.0 / 3.0 * a * b * std::exp(b * (I1c - 3)) * (k - 1 / (k * k)),
      material("mitral_posterior", 0).stress(diagonal(k, r, r), e, 0, 0)[0][0]);
  }
  {
    // chordae, uniaxial compression 0.9 along f: P11 = 2/3 a (k - k^{-2}) only
    const double a = 4.091e4 * kPa, k = 0.9, r = 1 / std::sqrt(k);
    reduced("chordae (chordae_tricuspid) uniaxial 0.9, fibres compressed: P11 "
            "= 2/3 a (k - k^-2)",
            2.0 / 3.0 * a * (k - 1 / (k * k)),
            material("chordae_tricuspid", 0)
              .stress(diagonal(k, r, r), e, 0, 0)[0][0]);
  }
  {
    // St Venant-Kirchhoff, F = diag(l, 1, 1): E11 = (l^2 - 1)/2, P11 = l
    // (lambda + 2 mu) E11
    MaterialParameters p;
    p.law    = Law::st_venant_kirchhoff;
    p.a      = 0.5e6;
    p.lambda = 2.0e6;
    p.beta   = 0;
    reduced("st_venant_kirchhoff plain uniaxial 1.1: P11 = l (lambda + 2 mu) "
            "(l^2 - 1)/2",
            l * (2.0e6 + 1.0e6) * (l * l - 1) / 2,
            Material(p).stress(diagonal(l, 1, 1), e, 0, 0)[0][0]);
  }
  return 0;
}
