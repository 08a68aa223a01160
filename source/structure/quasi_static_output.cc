#include <deal.II/base/quadrature_lib.h>

#include <deal.II/fe/fe_values.h>
#include <deal.II/numerics/data_out.h>

#include <ifed/base/exceptions.h>
#include <ifed/base/units.h>
#include <ifed/structure/activation.h>
#include <ifed/structure/mesh.h>
#include <ifed/structure/quasi_static_solver.h>
#include <ifed/structure/thick_cylinder.h>
#include <ifed/structure/thick_sphere.h>

#include <iomanip>
#include <limits>

namespace ifed
{
  namespace structure
  {
    namespace
    {
      const double nan = std::numeric_limits<double>::quiet_NaN();
    } // namespace

    template <int dim>
    double
    QuasiStaticSolver<dim>::cavity_volume(
      const TrilinosWrappers::MPI::Vector &u) const
    {
      if (parameters.cavity_id < 0)
        return nan;
      const QGaussSimplex<dim - 1> face_quad(parameters.quadrature_points + 1);
      FEFaceValues<dim>            ffv(*part.mapping,
                            *part.fe,
                            face_quad,
                            update_values | update_gradients |
                              update_normal_vectors | update_JxW_values |
                              update_quadrature_points);
      const FEValuesExtractors::Vector disp(0);
      std::vector<Tensor<2, dim>>      g(face_quad.size());
      std::vector<Tensor<1, dim>>      v(face_quad.size());
      double                           V = 0;
      for (const auto &cell : part.dof_handler.active_cell_iterators())
        if (cell->is_locally_owned())
          for (const auto f : cell->face_indices())
            if (cell->face(f)->at_boundary() &&
                cell->face(f)->boundary_id() ==
                  static_cast<unsigned int>(parameters.cavity_id))
              {
                ffv.reinit(cell, f);
                ffv[disp].get_function_gradients(u, g);
                ffv[disp].get_function_values(u, v);
                for (unsigned int q = 0; q < face_quad.size(); ++q)
                  {
                    const Tensor<2, dim> F =
                      unit_symmetric_tensor<dim>() + g[q];
                    const Tensor<1, dim> nda =
                      determinant(F) *
                      (transpose(invert(F)) * ffv.normal_vector(q)) *
                      ffv.JxW(q);
                    // z (3D) or y (2D: the area between the surface and the
                    // base line)
                    const unsigned int h = dim - 1;
                    const double       z = ffv.quadrature_point(q)[h] + v[q][h];
                    // The solid's outward normal points into the cavity.
                    V -= (z - parameters.cavity_base) * nda[h];
                  }
              }
      return Utilities::MPI::sum(V, comm);
    }

    template <int dim>
    std::vector<Point<3>>
    QuasiStaticSolver<dim>::probe_positions() const
    {
      std::vector<Point<3>>             out;
      const std::vector<Tensor<1, dim>> u = probes->displacements(solution);
      for (unsigned int i = 0; i < probes->size(); ++i)
        {
          Point<3> x;
          for (unsigned int d = 0; d < dim; ++d)
            x[d] = probes->reference_points()[i][d] + u[i][d];
          out.push_back(x);
        }
      return out;
    }

    template <int dim>
    double
    QuasiStaticSolver<dim>::displacement_norm() const
    {
      TrilinosWrappers::MPI::Vector u(part.owned, comm);
      u = solution;
      return u.l2_norm();
    }

    template <int dim>
    LoadLevelResult
    QuasiStaticSolver<dim>::current_result(const double load) const
    {
      LoadLevelResult res;
      res.load            = load;
      res.cavity_volume   = cavity_volume();
      res.cavity_pressure = nan;
      if (volume_control)
        res.cavity_pressure = cavity_pressure;
      else if (parameters.cavity_id >= 0 &&
               parameters.pressure.count(
                 static_cast<unsigned int>(parameters.cavity_id)) > 0)
        res.cavity_pressure =
          load * parameters.pressure.at(
                   static_cast<unsigned int>(parameters.cavity_id));
      res.probe_positions = probe_positions();
      return res;
    }

    template <int dim>
    void
    QuasiStaticSolver<dim>::record_level(const double load)
    {
      const LoadLevelResult res = current_result(load);
      results.push_back(res);
      std::vector<double> row = {load,
                                 res.cavity_volume / units::mL,
                                 res.cavity_pressure / units::kPa};
      for (const auto &x : res.probe_positions)
        for (unsigned int d = 0; d < 3; ++d)
          row.push_back(x[d] / units::mm);
      level_series.add_row(row);
      if (Utilities::MPI::this_mpi_process(comm) == 0)
        level_series.flush();

      log << "  load " << std::setw(8) << load;
      if (parameters.cavity_id >= 0)
        log << "  cavity volume " << std::setprecision(6)
            << res.cavity_volume / units::mL << " mL";
      if (volume_control)
        log << "  cavity pressure " << cavity_pressure / units::kPa << " kPa";
      for (unsigned int i = 0; i < res.probe_positions.size(); ++i)
        log << "  " << parameters.probes[i].name << " = ("
            << res.probe_positions[i][0] / units::mm << ", "
            << res.probe_positions[i][1] / units::mm << ", "
            << res.probe_positions[i][2] / units::mm << ") mm";
      log << "\n";
    }

    template <int dim>
    void
    QuasiStaticSolver<dim>::write_output(const double       load,
                                         const unsigned int index)
    {
      if (!parameters.write_vtu)
        return;
      // on the reference mesh (warp by the displacement), the time being the
      // load
      output.write(solution,
                   load,
                   index,
                   false,
                   load,
                   parameters.active_tension,
                   {},
                   [&](DataOut<dim> &data_out) {
                     if (mixed)
                       data_out.add_data_vector(pressure_dof_handler,
                                                pressure,
                                                "pressure");
                   });
    }

    template <int dim>
    void
    QuasiStaticSolver<dim>::fill_summary(Summary &s) const
    {
      summarize_discretization(s);
      summarize_costs(s);
      if (dim == 3)
        s.set("fibre_orthonormality_error",
              part.fibres.orthonormality_error(comm));
      summarize_body_volume_change(s);
      if (parameters.fibre_rule == "laplace_transmural")
        {
          s.set("transmural_phi_min", part.fibres.phi_min);
          s.set("transmural_phi_max", part.fibres.phi_max);
          if (part.fibres.land_rule_angle_mean >= 0)
            s.set("fibre_angle_to_land_rule_mean_deg",
                  part.fibres.land_rule_angle_mean);
        }
      summarize_last_level(s);
      if (parameters.thick_sphere)
        fill_thick_sphere_summary(s);
      if (parameters.thick_cylinder)
        fill_thick_cylinder_summary(s);
      if (parameters.klotz)
        fill_klotz_summary(s);
      s.set("structure_state_checksum", state_checksum());
    }

    template <int dim>
    void
    QuasiStaticSolver<dim>::summarize_discretization(Summary &s) const
    {
      s.set("structure_cells", double(part.tria.n_global_active_cells()));
      s.set("structure_dofs",
            double(part.dof_handler.n_dofs() +
                   (mixed ? pressure_dof_handler.n_dofs() : 0)));
      if (mixed)
        s.set("structure_pressure_dofs", double(pressure_dof_handler.n_dofs()));
      s.set("element_degree", double(parameters.degree));
    }

    template <int dim>
    void
    QuasiStaticSolver<dim>::summarize_costs(Summary &s) const
    {
      s.set("load_steps", double(n_load_steps));
      s.set("load_step_cuts", double(n_cuts));
      s.set("newton_iterations", double(total_newton));
      s.set("linear_iterations", double(total_linear));
      s.set("linear_iterations_per_newton",
            total_newton > 0 ? double(total_linear) / total_newton : 0.0);
      s.set("linear_iterations_per_newton_max", double(max_linear_newton));
      s.set("assembly_seconds", assembly_seconds);
      s.set("assembly_cells_per_second",
            assembly_seconds > 0
              ? n_assemblies * double(part.tria.n_global_active_cells()) /
                  assembly_seconds
              : 0.0);
      s.set("linear_solve_seconds", solve_seconds);
      s.set("setup_seconds", setup_seconds);
    }

    template <int dim>
    void
    QuasiStaticSolver<dim>::summarize_body_volume_change(Summary &s) const
    {
      // The relative volume change of the whole body, int (J - 1) dX /
      // int dX (0 for an incompressible material; the mixed formulation
      // makes it int (exp(p/Beta) - 1) dX / int dX exactly).
      const QGaussSimplex<dim>    quad(parameters.quadrature_points + 1);
      FEValues<dim>               fev(*part.mapping,
                        *part.fe,
                        quad,
                        update_gradients | update_JxW_values);
      std::vector<Tensor<2, dim>> g(quad.size());
      double                      V = 0, dV = 0;
      for (const auto &cell : part.dof_handler.active_cell_iterators())
        if (cell->is_locally_owned())
          {
            fev.reinit(cell);
            fev[FEValuesExtractors::Vector(0)].get_function_gradients(solution,
                                                                      g);
            for (unsigned int q = 0; q < quad.size(); ++q)
              {
                V += fev.JxW(q);
                dV += (determinant(unit_symmetric_tensor<dim>() + g[q]) - 1.0) *
                      fev.JxW(q);
              }
          }
      s.set("body_volume_change",
            Utilities::MPI::sum(dV, comm) / Utilities::MPI::sum(V, comm));
    }

    template <int dim>
    void
    QuasiStaticSolver<dim>::summarize_last_level(Summary &s) const
    {
      const LoadLevelResult &last = results.back();
      for (unsigned int i = 0; i < parameters.probes.size(); ++i)
        {
          const std::string &name = parameters.probes[i].name;
          s.set(name + "_x_mm", last.probe_positions[i][0] / units::mm);
          s.set(name + "_y_mm", last.probe_positions[i][1] / units::mm);
          s.set(name + "_z_mm", last.probe_positions[i][2] / units::mm);
        }
      if (parameters.cavity_id >= 0)
        {
          s.set("cavity_volume_reference_ml", reference_volume / units::mL);
          s.set("cavity_volume_ml", last.cavity_volume / units::mL);
          if (std::isfinite(last.cavity_pressure))
            s.set("cavity_pressure_kpa", last.cavity_pressure / units::kPa);
          if (volume_control)
            for (unsigned int k = 1; k < results.size(); ++k)
              s.set("cavity_pressure_level_" + std::to_string(k) + "_kpa",
                    results[k].cavity_pressure / units::kPa);
        }
    }

    template <int dim>
    void
    QuasiStaticSolver<dim>::fill_thick_cylinder_summary(Summary &s) const
    {
      // the inner radius at every level against the closed form
      const double A     = parameters.annulus_radii[0] * parameters.length_unit;
      const double B     = parameters.annulus_radii[1] * parameters.length_unit;
      const double mu    = parameters.materials.at(0).a;
      double       worst = 0, a = A, a_exact = A;
      for (const auto &r : results)
        {
          if (r.load <= 0)
            continue;
          const Point<3> O(parameters.annulus_centre[0] *
                             parameters.length_unit,
                           parameters.annulus_centre[1] *
                             parameters.length_unit,
                           0);
          a       = (r.probe_positions[0] - O).norm();
          a_exact = thick_cylinder::inner_radius(
            r.load * parameters.pressure.at(1), A, B, mu);
          worst = std::max(worst, std::abs(a - a_exact) / (a_exact - A));
        }
      s.set("thick_cylinder_radius_error_max", worst);
      s.set("thick_cylinder_inner_radius_mm", a / units::mm);
      s.set("thick_cylinder_inner_radius_exact_mm", a_exact / units::mm);
    }

    template <int dim>
    void
    QuasiStaticSolver<dim>::fill_klotz_summary(Summary &s) const
    {
      // Klotz et al. 2006: EDP = A_n EDV_n^B_n, EDV_n = (V-V0)/(V30-V0),
      // with V0 the unloaded model volume (the seed paper's convention).
      // Under volume control V30 is interpolated linearly between the
      // levels whose pressures bracket 30 mmHg.
      const double An = 27.78, Bn = 2.76;
      require(volume_control ||
                parameters.pressure.count(
                  static_cast<unsigned int>(parameters.cavity_id)) > 0,
              "Structure/Measurements/Klotz: the cavity boundary carries "
              "no Pressure and no Cavity volume");
      const double V30   = klotz_volume_at_30_mmhg();
      double       e_all = 0, e_525 = 0;
      unsigned int n_all = 0, n_525 = 0;
      CsvSeries    klotz(parameters.output_directory + "/klotz.csv",
                      {"pressure_mmhg",
                          "volume_ml",
                          "edv_normalized",
                          "klotz_pressure_mmhg"});
      for (const auto &r : results)
        {
          const double p = r.cavity_pressure / units::mmHg;
          const double En =
            (r.cavity_volume - reference_volume) / (V30 - reference_volume);
          const double pk = An * std::pow(std::max(En, 0.0), Bn);
          klotz.add_row({p, r.cavity_volume / units::mL, En, pk});
          // 1e-4 mmHg: the pressures of volume-controlled levels (see
          // klotz_volume_at_30_mmhg())
          if (p < 5.0 - 1e-4)
            continue;
          e_all += (p - pk) * (p - pk);
          ++n_all;
          if (p <= 25.0 + 1e-4)
            {
              e_525 += (p - pk) * (p - pk);
              ++n_525;
            }
          if (!volume_control)
            s.set("volume_at_" + std::to_string(int(std::round(p))) +
                    "_mmhg_ml",
                  r.cavity_volume / units::mL);
        }
      if (Utilities::MPI::this_mpi_process(comm) == 0)
        klotz.flush();
      s.set("klotz_rmse_mmhg", std::sqrt(e_all / std::max(1u, n_all)));
      s.set("klotz_rmse_5_25_mmhg", std::sqrt(e_525 / std::max(1u, n_525)));
    }

    template <int dim>
    double
    QuasiStaticSolver<dim>::klotz_volume_at_30_mmhg() const
    {
      double V30 = nan;
      for (unsigned int k = 0; k < results.size() && !std::isfinite(V30); ++k)
        {
          const double p1 = results[k].cavity_pressure / units::mmHg;
          // under volume control the pressure is solved for: to the
          // Newton tolerance (about 1e-7 relative), well inside 1e-4 mmHg
          if (std::abs(p1 - 30.0) < (volume_control ? 1e-4 : 1e-6))
            V30 = results[k].cavity_volume;
          else if (volume_control && k > 0 &&
                   results[k - 1].cavity_pressure / units::mmHg < 30.0 &&
                   p1 > 30.0)
            {
              const double p0 = results[k - 1].cavity_pressure / units::mmHg;
              V30             = results[k - 1].cavity_volume +
                    (30.0 - p0) / (p1 - p0) *
                      (results[k].cavity_volume - results[k - 1].cavity_volume);
            }
        }
      require(std::isfinite(V30),
              volume_control
                ? "Structure/Measurements/Klotz: no load level reaches 30 mmHg "
                  "(raise Cavity volume)"
                : "Structure/Measurements/Klotz: no load level gives 30 mmHg");
      return V30;
    }

    template <int dim>
    void
    QuasiStaticSolver<dim>::fill_failure_summary(Summary &s) const
    {
      s.set("structure_cells", double(part.tria.n_global_active_cells()));
      s.set("element_degree", double(parameters.degree));
      s.set("load_steps", double(n_load_steps));
      s.set("load_step_cuts", double(n_cuts));
      s.set("newton_iterations", double(total_newton));
      s.set("failed_at_load", failed_load);
      s.set("last_converged_load", last_converged.load);
      if (parameters.cavity_id >= 0)
        s.set("last_converged_cavity_volume_ml",
              last_converged.cavity_volume / units::mL);
      if (std::isfinite(last_converged.cavity_pressure))
        s.set("last_converged_cavity_pressure_kpa",
              last_converged.cavity_pressure / units::kPa);
      for (unsigned int i = 0; i < parameters.probes.size(); ++i)
        for (unsigned int d = 0; d < 3; ++d)
          s.set("last_converged_" + parameters.probes[i].name + "_" +
                  std::string(1, char('x' + d)) + "_mm",
                last_converged.probe_positions[i][d] / units::mm);
      s.set("last_converged_min_det_f", last_min_jacobian);
      if (std::isfinite(load_slope_ratio))
        s.set("load_slope_ratio", load_slope_ratio);
      s.set("limit_load_suspected", limit_suspected ? 1.0 : 0.0);
    }

    template <int dim>
    void
    QuasiStaticSolver<dim>::fill_thick_sphere_summary(Summary &s) const
    {
      const double lu   = parameters.length_unit;
      const double A    = parameters.annulus_radii[0] * lu,
                   B    = parameters.annulus_radii[1] * lu;
      const double   mu = parameters.materials.at(0).a;
      const Point<3> O(parameters.annulus_centre[0] * lu,
                       parameters.annulus_centre[1] * lu,
                       parameters.annulus_centre[2] * lu);
      const double   a_limit = thick_sphere::limit_radius(A, B, mu);
      const double   p_limit = thick_sphere::inner_pressure(a_limit, A, B, mu);
      s.set("thick_sphere_limit_pressure_exact_kpa", p_limit / units::kPa);
      s.set("thick_sphere_limit_radius_exact_mm", a_limit / units::mm);
      std::vector<double> a, p;
      for (const auto &r : results)
        {
          a.push_back((r.probe_positions[0] - O).norm());
          p.push_back(r.cavity_pressure);
        }
      double worst = 0;
      if (!volume_control)
        {
          // the inner radius at every level against the closed form
          double a_exact = A;
          for (unsigned int k = 1; k < a.size(); ++k)
            {
              a_exact = p[k] < p_limit
                          ? thick_sphere::inner_radius(p[k], A, B, mu)
                          : nan;
              worst = std::max(worst, std::abs(a[k] - a_exact) / (a_exact - A));
            }
          s.set("thick_sphere_radius_error_max",
                std::isfinite(worst) ? worst : 1e300);
          s.set("thick_sphere_inner_radius_mm", a.back() / units::mm);
          s.set("thick_sphere_inner_radius_exact_mm", a_exact / units::mm);
          return;
        }
      // the cavity pressure against p(a) at the measured inner radius
      unsigned int k_max = 0;
      for (unsigned int k = 1; k < a.size(); ++k)
        {
          worst =
            std::max(worst,
                     std::abs(p[k] -
                              thick_sphere::inner_pressure(a[k], A, B, mu)) /
                       p_limit);
          if (p[k] > p[k_max])
            k_max = k;
        }
      s.set("thick_sphere_pressure_error_max", worst);
      // the largest level pressure, refined by the parabola p(a) through it
      // and its neighbours
      double a_top = a[k_max], p_top = p[k_max];
      if (k_max > 0 && k_max + 1 < a.size())
        {
          const double x0 = a[k_max - 1], x1 = a[k_max], x2 = a[k_max + 1];
          const double f01  = (p[k_max] - p[k_max - 1]) / (x1 - x0);
          const double f12  = (p[k_max + 1] - p[k_max]) / (x2 - x1);
          const double f012 = (f12 - f01) / (x2 - x0);
          if (f012 < 0)
            {
              a_top = 0.5 * (x0 + x1) - f01 / (2 * f012);
              p_top = p[k_max - 1] + f01 * (a_top - x0) +
                      f012 * (a_top - x0) * (a_top - x1);
            }
        }
      s.set("thick_sphere_limit_pressure_kpa", p_top / units::kPa);
      s.set("thick_sphere_limit_radius_mm", a_top / units::mm);
    }

#define IFED_INSTANTIATE(dim)                                                   \
  template double QuasiStaticSolver<dim>::cavity_volume(                        \
    const TrilinosWrappers::MPI::Vector &u) const;                              \
  template std::vector<Point<3>> QuasiStaticSolver<dim>::probe_positions()      \
    const;                                                                      \
  template double          QuasiStaticSolver<dim>::displacement_norm() const;   \
  template LoadLevelResult QuasiStaticSolver<dim>::current_result(              \
    const double load) const;                                                   \
  template void QuasiStaticSolver<dim>::record_level(const double load);        \
  template void QuasiStaticSolver<dim>::write_output(                           \
    const double load, const unsigned int index);                               \
  template void QuasiStaticSolver<dim>::fill_summary(Summary &s) const;         \
  template void QuasiStaticSolver<dim>::fill_failure_summary(Summary &s)        \
    const;                                                                      \
  template void QuasiStaticSolver<dim>::fill_thick_sphere_summary(Summary &s)   \
    const;                                                                      \
  template void QuasiStaticSolver<dim>::summarize_discretization(Summary &s)    \
    const;                                                                      \
  template void QuasiStaticSolver<dim>::summarize_costs(Summary &s) const;      \
  template void QuasiStaticSolver<dim>::summarize_body_volume_change(           \
    Summary &s) const;                                                          \
  template void QuasiStaticSolver<dim>::summarize_last_level(Summary &s)        \
    const;                                                                      \
  template void QuasiStaticSolver<dim>::fill_thick_cylinder_summary(            \
    Summary &s) const;                                                          \
  template void   QuasiStaticSolver<dim>::fill_klotz_summary(Summary &s) const; \
  template double QuasiStaticSolver<dim>::klotz_volume_at_30_mmhg() const;

    IFED_INSTANTIATE(2)
    IFED_INSTANTIATE(3)
#undef IFED_INSTANTIATE
  } // namespace structure
} // namespace ifed
