// ifed-heart: micro-benchmarks for contrib/benchmarks/fluid_study.py (not a
// test).
//   ifed-bench stream [MB]                      STREAM triad a = b + s c, GB/s
//   ifed-bench mg dim N wall|open|periodic c alpha [double|single]
//                                               V-cycle factor, time, exchange
//                                               time
//   ifed-bench kernel NAME [points]             ns per point of Kernel::weights
//                                               (the batch call, points at
//                                               random shifts)
//   ifed-bench material LAW                     ns per Material::stress (plane
//   strain,
//                                               3D) and stress_and_tangent
//                                               (LAW: a preset or neo_hookean)
// c = -1: cell-centred (pressure), 0: face-centred (velocity component 0);
// alpha: the Helmholtz coefficient (0: Poisson), h = 1/N, beta = 1.
#include <deal.II/base/mpi.h>

#include <ifed/coupling/kernel.h>
#include <ifed/fluid/multigrid.h>
#include <ifed/structure/material.h>

#include <chrono>
#include <iostream>
#include <random>
#include <string>
#include <vector>

using namespace ifed::fluid;

int
main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  const bool                               root =
    dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0;
  const std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty())
    {
      std::cerr << "usage: ifed-bench stream [MB] | mg dim N "
                   "wall|open|periodic centring alpha "
                   "[double|single] | kernel NAME [points] | material LAW\n";
      return 1;
    }
  if (args[0] == "stream")
    {
      // per rank: three arrays of MB megabytes each (default 200, far beyond
      // cache)
      const std::size_t n =
        std::size_t(args.size() > 1 ? std::stod(args[1]) : 200.0) * 1000000 / 8;
      std::vector<double> a(n, 0.0), b(n, 1.0), c(n, 2.0);
      double              best = 1e300;
      for (int rep = 0; rep < 10; ++rep)
        {
          MPI_Barrier(MPI_COMM_WORLD);
          const double t0 = MPI_Wtime();
          const double s  = 3.0 + rep * 1e-3;
          for (std::size_t i = 0; i < n; ++i)
            a[i] = b[i] + s * c[i];
          MPI_Barrier(MPI_COMM_WORLD);
          best = std::min(best, MPI_Wtime() - t0);
        }
      double    check = a[n / 2];
      const int ranks = dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD);
      if (root)
        std::cout << "triad_GBps " << 3.0 * 8.0 * n * ranks / best / 1e9
                  << " ranks " << ranks << " check " << check << "\n";
      return 0;
    }
  if (args[0] == "mg" && (args.size() == 6 || args.size() == 7))
    {
      const unsigned int  dim   = std::stoi(args[1]);
      const int           N     = std::stoi(args[2]);
      const std::string   bc    = args[3];
      const int           c     = std::stoi(args[4]);
      const double        alpha = std::stod(args[5]);
      std::array<bool, 3> periodic{
        {bc == "periodic", bc == "periodic", bc == "periodic"}};
      Layout L =
        decompose(MPI_COMM_WORLD, dim, {{N, N, dim == 3 ? N : 1}}, periodic, 4);
      OpenTest open = [&](unsigned int, const std::array<double, 3> &) {
        return bc == "open";
      };
      MultigridParameters mp;
      mp.single_precision = args.size() == 7 && args[6] == "single";
      Multigrid mg(L, c, {{0, 0, 0}}, 1.0 / N, open, mp);
      mg.set_coefficients(alpha, 1.0);
      const double factor = measure_vcycle_factor(mg, L, c);
      // time of one V-cycle
      std::vector<double> b(L.size, 1.0), x(L.size, 0.0);
      if (mg.singular())
        mg.remove_mean(L, b.data());
      mg.zero_fixed(b.data());
      mg.vcycle(b.data(), x.data());
      MPI_Barrier(MPI_COMM_WORLD);
      const double t0 = MPI_Wtime(), e0 = Layout::exchange_seconds;
      const int    reps = 5;
      for (int r = 0; r < reps; ++r)
        mg.vcycle(b.data(), x.data());
      MPI_Barrier(MPI_COMM_WORLD);
      const double t  = (MPI_Wtime() - t0) / reps,
                   te = (Layout::exchange_seconds - e0) / reps;
      // the exchange alone (width 1, the V-cycle's) on the fine level
      MPI_Barrier(MPI_COMM_WORLD);
      const double t1 = MPI_Wtime();
      for (int r = 0; r < 20; ++r)
        L.exchange(x.data(), 1);
      MPI_Barrier(MPI_COMM_WORLD);
      const double tx = (MPI_Wtime() - t1) / 20;
      if (root)
        std::cout << "fine_exchange_seconds " << tx << "\n";
      if (root)
        std::cout << "factor " << factor << " levels " << mg.n_levels()
                  << " vcycle_seconds " << t << " exchange_seconds " << te
                  << "\n";
      return 0;
    }
  if (args[0] == "kernel" && (args.size() == 2 || args.size() == 3))
    {
      // the weights of n points (default: ex4's elemental point count), best of
      // 10 repetitions of 100 calls
      const ifed::coupling::Kernel kernel(args[1]);
      const std::size_t   n = args.size() == 3 ? std::stoul(args[2]) : 14600;
      std::vector<double> x(n), w(n * kernel.support());
      std::vector<int>    first(n);
      std::mt19937        g(1);
      std::uniform_real_distribution<double> position(10.0, 50.0);
      for (auto &v : x)
        v = position(g);
      double best = 1e300, check = 0;
      for (int rep = 0; rep < 10; ++rep)
        {
          const auto t0 = std::chrono::steady_clock::now();
          for (int call = 0; call < 100; ++call)
            {
              x[call % n] += 1e-9; // a changed input per call
              kernel.weights(n, x.data(), first.data(), w.data());
              check += w[call % w.size()];
            }
          best = std::min(best,
                          std::chrono::duration<double>(
                            std::chrono::steady_clock::now() - t0)
                            .count());
        }
      if (root)
        std::cout << "kernel " << args[1] << " points " << n << " ns_per_point "
                  << best / 100 / n * 1e9 << " check " << check << "\n";
      return 0;
    }
  if (args[0] == "material" && args.size() == 2)
    {
      // a fibre-stretched, sheared F with an active fibre strain; the best of 5
      // repetitions
      using namespace ifed::structure;
      MaterialParameters m;
      if (args[1] == "neo_hookean")
        {
          m.law = Law::neo_hookean;
          m.a   = 2e3;
        }
      else
        Material::apply_preset(args[1], m);
      m.beta       = 5e4;
      m.activation = "none";
      const Material mat(m);
      FibreFrame     frame;
      frame.f = dealii::Tensor<1, 3>({0.8, 0.6, 0.0});
      frame.s = dealii::Tensor<1, 3>({-0.6, 0.8, 0.0});
      frame.n = dealii::Tensor<1, 3>({0.0, 0.0, 1.0});
      dealii::Tensor<2, 3> F;
      F[0][0] = 1.1, F[0][1] = 0.05, F[1][1] = 0.95, F[2][2] = 1.0;
      double check = 0;
      for (const std::string what :
           {"plane_strain_stress", "stress", "stress_and_tangent"})
        {
          const int n    = what == "stress_and_tangent" ? 20000 : 200000;
          double    best = 1e300;
          for (int rep = 0; rep < 5; ++rep)
            {
              const auto t0 = std::chrono::steady_clock::now();
              for (int i = 0; i < n; ++i)
                {
                  F[0][0] = 1.1 + 1e-9 * i;
                  if (what == "stress_and_tangent")
                    {
                      dealii::Tensor<2, 3> P;
                      dealii::Tensor<4, 3> A;
                      mat.stress_and_tangent(F, frame, -0.05, 0.0, P, A);
                      check += A[0][0][0][0];
                    }
                  else
                    check += mat.stress(F,
                                        frame,
                                        -0.05,
                                        0.0,
                                        what == "plane_strain_stress")[0][0];
                }
              best = std::min(best,
                              std::chrono::duration<double>(
                                std::chrono::steady_clock::now() - t0)
                                .count());
            }
          if (root)
            std::cout << "material " << args[1] << " " << what << " ns "
                      << best / n * 1e9 << "\n";
        }
      if (root)
        std::cout << "check " << check << "\n";
      return 0;
    }
  std::cerr << "ifed-bench: unknown command\n";
  return 1;
}
