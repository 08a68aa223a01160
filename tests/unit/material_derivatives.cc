// Every tissue law: P against central differences of W, the tangent against
// central differences of P, zero stress in the reference state,
// objectivity, and (for the fibre laws) tension-only behaviour.
#include <ifed/structure/material.h>

#include "../tests.h"

using namespace dealii;
using namespace ifed::structure;

namespace
{
  Tensor<2, 3>
  random_F(const double amplitude)
  {
    Tensor<2, 3> F;
    for (unsigned int i = 0; i < 3; ++i)
      for (unsigned int j = 0; j < 3; ++j)
        F[i][j] =
          (i == j ? 1.0 : 0.0) + amplitude * ifed_tests::random_value(-1, 1);
    return F;
  }

  FibreFrame
  random_frame()
  {
    Tensor<1, 3> a, b;
    for (unsigned int d = 0; d < 3; ++d)
      {
        a[d] = ifed_tests::random_value(-1, 1);
        b[d] = ifed_tests::random_value(-1, 1);
      }
    FibreFrame fr;
    fr.f = a / a.norm();
    fr.s = b - (b * fr.f) * fr.f;
    fr.s /= fr.s.norm();
    fr.n = cross_product_3d(fr.f, fr.s);
    return fr;
  }

  Tensor<2, 3>
  rotation(const double angle, Tensor<1, 3> axis)
  {
    axis /= axis.norm();
    Tensor<2, 3> Q;
    const double c = std::cos(angle), s = std::sin(angle);
    for (unsigned int i = 0; i < 3; ++i)
      for (unsigned int j = 0; j < 3; ++j)
        {
          Q[i][j] = (i == j ? c : 0.0) + (1 - c) * axis[i] * axis[j];
          for (unsigned int k = 0; k < 3; ++k)
            {
              const int eps = (i == j || j == k || i == k)
                                ? 0
                                : (((j - i + 3) % 3 == 1) ? 1 : -1);
              Q[i][j] -= s * eps * axis[k];
            }
        }
    return Q;
  }
} // namespace

int
main()
{
  ifed_tests::initlog();
  // Relative tolerances of the finite-difference checks: central
  // differences with step h = 1e-6 (relative to |F| ~ 1) have truncation
  // error O(h^2 W''') ~ 1e-10 and round-off O(eps W / h) ~ 1e-10 relative to
  // the stresses here; 1e-6 leaves four orders of margin and still catches
  // any wrong term (which gives O(1) relative errors).
  const double h = 1e-6, tol = 1e-6;

  // every preset, and the laws that no preset uses (St Venant-Kirchhoff
  // with the Turek-Hron beam's mu = 0.5 MPa, nu = 0.4: lambda = 2 MPa)
  std::vector<std::pair<std::string, MaterialParameters>> cases;
  for (const std::string &preset : Material::preset_names())
    {
      MaterialParameters p;
      Material::apply_preset(preset, p);
      cases.emplace_back(preset, p);
    }
  {
    MaterialParameters p;
    p.law      = Law::st_venant_kirchhoff;
    p.law_name = "st_venant_kirchhoff";
    p.a        = 0.5e6;
    p.lambda   = 2.0e6;
    p.beta     = 0;
    cases.emplace_back("no preset", p);
  }
  for (auto &[preset, p] : cases)
    {
      p.prestrain_gamma_f = 0; // zero stress in the reference state
      const Material mat(p);

      double err_P = 0, err_A = 0, err_zero = 0, err_obj = 0, err_plane = 0;
      for (unsigned int trial = 0; trial < 5; ++trial)
        {
          const Tensor<2, 3> F     = random_F(0.15);
          const FibreFrame   frame = random_frame();
          // Exercise active strain and active stress as well.
          const double gamma_f = (trial % 2 == 0) ? -0.1 : 0.0;
          const double Ta      = (trial == 3) ? 5e3 : 0.0;

          Tensor<2, 3> P;
          Tensor<4, 3> A;
          mat.stress_and_tangent(F, frame, gamma_f, Ta, P, A);
          const Tensor<2, 3> P1 = mat.stress(F, frame, gamma_f, Ta);
          err_P                 = std::max(err_P, (P - P1).norm() / P.norm());
          for (unsigned int i = 0; i < 3; ++i)
            for (unsigned int j = 0; j < 3; ++j)
              {
                Tensor<2, 3> Fp = F, Fm = F;
                Fp[i][j] += h;
                Fm[i][j] -= h;
                const double dW = (mat.energy(Fp, frame, gamma_f, Ta) -
                                   mat.energy(Fm, frame, gamma_f, Ta)) /
                                  (2 * h);
                err_P = std::max(err_P, std::abs(dW - P[i][j]) / P.norm());
                const Tensor<2, 3> dP = (mat.stress(Fp, frame, gamma_f, Ta) -
                                         mat.stress(Fm, frame, gamma_f, Ta)) /
                                        (2 * h);
                double norm_A = 0;
                for (unsigned int k = 0; k < 3; ++k)
                  for (unsigned int l = 0; l < 3; ++l)
                    norm_A = std::max(norm_A, std::abs(A[k][l][i][j]));
                for (unsigned int k = 0; k < 3; ++k)
                  for (unsigned int l = 0; l < 3; ++l)
                    err_A =
                      std::max(err_A,
                               std::abs(dP[k][l] - A[k][l][i][j]) / norm_A);
              }

          // Plane strain (F_a3 = F_3a = 0, F_33 = 1): the in-plane P of the
          // 4-direction AD equals the full one's (the same arithmetic per
          // derivative: round-off)
          {
            Tensor<2, 3> F2 = unit_symmetric_tensor<3>();
            for (unsigned int a = 0; a < 2; ++a)
              for (unsigned int b = 0; b < 2; ++b)
                F2[a][b] = F[a][b];
            const Tensor<2, 3> full  = mat.stress(F2, frame, gamma_f, Ta);
            const Tensor<2, 3> plane = mat.stress(F2, frame, gamma_f, Ta, true);
            for (unsigned int a = 0; a < 2; ++a)
              for (unsigned int b = 0; b < 2; ++b)
                err_plane =
                  std::max(err_plane,
                           std::abs(plane[a][b] - full[a][b]) / full.norm());
          }

          // Objectivity: W(QF) = W(F) and P(QF) = Q P(F).
          Tensor<1, 3> axis;
          for (unsigned int d = 0; d < 3; ++d)
            axis[d] = ifed_tests::random_value(-1, 1);
          const Tensor<2, 3> Q = rotation(ifed_tests::random_value(0, 3), axis);
          const double       W = mat.energy(F, frame, gamma_f, Ta);
          err_obj =
            std::max(err_obj,
                     std::abs(mat.energy(Q * F, frame, gamma_f, Ta) - W) /
                       std::max(std::abs(W), 1.0));
          err_obj =
            std::max(err_obj,
                     (mat.stress(Q * F, frame, gamma_f, Ta) - Q * P).norm() /
                       P.norm());
        }
      // Reference state: P(I) = 0 (no active strain, no prestrain).
      const Tensor<2, 3> I = unit_symmetric_tensor<3>();
      err_zero             = mat.stress(I, random_frame(), 0, 0).norm() /
                 mat.get_parameters().shear_modulus();

      deallog << preset << " (" << p.law_name << "): dW/dF "
              << ifed_tests::ok(err_P < tol) << ", dP/dF "
              << ifed_tests::ok(err_A < tol) << ", P(I) = 0 "
              << ifed_tests::ok(err_zero < 1e-12) << ", objectivity "
              << ifed_tests::ok(err_obj < 1e-12) << ", in-plane P "
              << ifed_tests::ok(err_plane < 1e-14) << std::endl;
      if (err_P >= tol || err_A >= tol || err_zero >= 1e-12 ||
          err_obj >= 1e-12 || err_plane >= 1e-14)
        deallog << "  errors: " << err_P << ' ' << err_A << ' ' << err_zero
                << ' ' << err_obj << ' ' << err_plane << std::endl;
    }

  // St Venant-Kirchhoff and neo-Hookean (the aorta's parameters): their
  // stress (in closed form without active strain and stress) against the
  // automatic derivative of the energy, in 3D and in plane strain, at random
  // F (the same value up to round-off: 1e-12 relative)
  for (const std::size_t c : {cases.size() - 1, std::size_t(0)})
    {
      const auto &[name, p] = cases[c];
      const Material mat(p);
      double         err = 0;
      for (unsigned int trial = 0; trial < 6; ++trial)
        {
          Tensor<2, 3> F = random_F(0.2), P;
          Tensor<4, 3> A;
          if (trial % 2)
            for (unsigned int i = 0; i < 3; ++i)
              for (unsigned int j = 0; j < 3; ++j)
                F[i][j] = i < 2 && j < 2 ? F[i][j] : double(i == j);
          mat.stress_and_tangent(F, random_frame(), 0, 0, P, A);
          err = std::max(err,
                         (mat.stress(F, random_frame(), 0, 0) - P).norm() /
                           P.norm());
          if (trial % 2)
            {
              Tensor<2, 3> in_plane = P;
              for (unsigned int i = 0; i < 3; ++i)
                in_plane[i][2] = in_plane[2][i] = 0;
              err = std::max(
                err,
                (mat.stress(F, random_frame(), 0, 0, true) - in_plane).norm() /
                  P.norm());
            }
        }
      deallog << p.law_name << " (" << name
              << "): closed-form P against the AD of W "
              << ifed_tests::ok(err < 1e-12) << std::endl;
    }

  // Tension only: with every fibre family compressed (stretch 0.9 along
  // f and s, volume kept), the fibre laws store exactly the energy of their
  // isotropic part (a_f = 0), whereas stretched fibres store more.
  for (const std::string preset :
       {"aortic_valve", "mitral_anterior", "chordae_tricuspid"})
    {
      MaterialParameters p;
      Material::apply_preset(preset, p);
      p.prestrain_gamma_f    = 0;
      MaterialParameters iso = p;
      iso.a_f                = 0;
      FibreFrame fr;
      fr.f = Tensor<1, 3>({1, 0, 0});
      fr.s = Tensor<1, 3>({0, 1, 0});
      fr.n = Tensor<1, 3>({0, 0, 1});
      Tensor<2, 3> Fc, Ft;
      Fc[0][0] = Fc[1][1] = 0.9;
      Fc[2][2]            = 1 / 0.81;
      Ft[0][0] = Ft[1][1] = 1.1;
      Ft[2][2]            = 1 / 1.21;
      const double Wc     = Material(p).energy(Fc, fr, 0, 0);
      const double Wci    = Material(iso).energy(Fc, fr, 0, 0);
      const double Wt     = Material(p).energy(Ft, fr, 0, 0);
      const double Wti    = Material(iso).energy(Ft, fr, 0, 0);
      deallog << preset << ": compressed fibres carry no load "
              << ifed_tests::ok(std::abs(Wc - Wci) <= 1e-14 * Wci)
              << ", stretched fibres do " << ifed_tests::ok(Wt > 1.01 * Wti)
              << std::endl;
    }
  return 0;
}
