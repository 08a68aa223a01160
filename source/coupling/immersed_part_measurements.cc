#include <deal.II/fe/fe_values.h>

#include <ifed/coupling/immersed_part.h>

#include <cmath>
#include <sstream>

#include <Epetra_Vector.h>

namespace ifed
{
  namespace coupling
  {
    using namespace dealii;

    template <int dim>
    double
    ImmersedPart<dim>::structure_measure(Point<dim> *centroid,
                                         double     *smallest_J) const
    {
      TrilinosWrappers::MPI::Vector u(part.owned, part.relevant, comm);
      u            = displacement;
      const auto m = part.deformed_measure(u);
      if (centroid)
        *centroid = m.centroid;
      if (smallest_J)
        *smallest_J = m.min_J;
      return m.measure;
    }

    template <int dim>
    double
    ImmersedPart<dim>::enclosed_measure() const
    {
      if (prm.enclosed_boundary_id < 0)
        return 0;
      TrilinosWrappers::MPI::Vector u(part.owned, part.relevant, comm);
      u = displacement;
      // -(1/dim) int chi . n da over the boundary, n da = J F^-T N dA the
      // structure's outward normal (it points into the enclosed region)
      FEFaceValues<dim>           ffv(*part.mapping,
                            *part.fe,
                            part.face_quadrature(),
                            update_values | update_gradients |
                              update_normal_vectors | update_JxW_values |
                              update_quadrature_points);
      std::vector<Tensor<2, dim>> g(part.face_quadrature().size());
      std::vector<Tensor<1, dim>> v(part.face_quadrature().size());
      double                      A = 0;
      for (const auto &cell : part.dof_handler.active_cell_iterators())
        if (cell->is_locally_owned())
          for (const auto f : cell->face_indices())
            if (cell->face(f)->at_boundary() &&
                cell->face(f)->boundary_id() ==
                  static_cast<types::boundary_id>(prm.enclosed_boundary_id))
              {
                ffv.reinit(cell, f);
                ffv[FEValuesExtractors::Vector(0)].get_function_gradients(u, g);
                ffv[FEValuesExtractors::Vector(0)].get_function_values(u, v);
                for (unsigned int q = 0; q < g.size(); ++q)
                  {
                    const Tensor<2, dim> F =
                      unit_symmetric_tensor<dim>() + g[q];
                    const Tensor<1, dim> nda =
                      determinant(F) *
                      (transpose(invert(F)) * ffv.normal_vector(q));
                    const Tensor<1, dim> x = ffv.quadrature_point(q) + v[q];
                    A -= x * nda * ffv.JxW(q) / dim;
                  }
              }
      return Utilities::MPI::sum(A, comm);
    }

    template <int dim>
    void
    ImmersedPart<dim>::setup_momentum_weights()
    {
      // int phi_i dX on the reference configuration, so that int U_h dX = sum_i
      // w_i U_i exactly
      part.assemble_cell_sums(
        part.quadrature(),
        [&](const auto &, const FEValues<dim> &fev, Vector<double> &local) {
          for (unsigned int i = 0; i < local.size(); ++i)
            for (unsigned int q = 0; q < fev.n_quadrature_points; ++q)
              local(i) +=
                fev.shape_value_component(i, q, part.component[i]) * fev.JxW(q);
        },
        momentum_weights);
    }

    template <int dim>
    double
    ImmersedPart<dim>::kinetic_energy() const
    {
      // with the fluid's density (a neutrally buoyant structure)
      const double *m = part.lumped_mass.trilinos_vector()[0],
                   *U = velocity.trilinos_vector()[0];
      double ke       = 0;
      for (const auto &node : node_owned_lids)
        for (unsigned int c = 0; c < dim; ++c)
          ke += 0.5 * fp.density * m[node[c]] * U[node[c]] * U[node[c]];
      return Utilities::MPI::sum(ke, comm) +
             (excess_mass ? excess_mass->kinetic_energy() : 0.0);
    }

    template <int dim>
    std::string
    ImmersedPart<dim>::instability_diagnosis() const
    {
      // a start from rest grows like a power of t, whose growth per step slows:
      // within the first steps only a growth no start has (1e6 in 16 steps, a
      // thousandfold speed) counts, or a growth that does not slow
      const std::size_t window = recent_kinetic_energy.size();
      if (window < 2)
        return "";
      double last = 0;
      for (const double e : recent_kinetic_energy)
        if (std::isfinite(e))
          last = e;
      const double first = recent_kinetic_energy.front(), growth = last / first;
      if (!(first > 0) ||
          !(growth > (n_steps < 48 ? 1e6 : 100) || exponential_growth()))
        return "";
      std::ostringstream s;
      s << "; the structure's kinetic energy grew " << growth
        << " times over the last " << window - 1 << " steps (to " << last
        << " J): " << instability_remedy();
      return s.str();
    }

    template <int dim>
    bool
    ImmersedPart<dim>::exponential_growth() const
    {
      // tenfold over the last 8 steps, and not slower than over the 8 steps
      // before (spans of even length, so that an energy alternating from step
      // to step is compared at the same phase)
      const std::size_t window = recent_kinetic_energy.size();
      if (window < 16)
        return false;
      const auto  &e     = recent_kinetic_energy;
      const double early = e[window - 8] / e[window - 16],
                   late  = e[window - 1] / e[window - 9];
      return e[window - 16] > 0 && e[window - 9] > 0 && std::isfinite(late) &&
             late >= 10 && late >= early;
    }

    template <int dim>
    std::string
    ImmersedPart<dim>::instability_remedy() const
    {
      std::ostringstream s;
      s << "the explicit coupling went unstable, the structure is too stiff "
           "for Fluid/Time/Time step = "
        << fp.time_step << " at h = " << fluid.cell_size()
        << " (its elastic waves cross a cell in a step); reduce the Time step "
           "(the volumetric estimate "
           "Coupling/Stability constant * h * sqrt(rho / Beta) covers Beta "
           "only, not the shear, fibre or "
           "St Venant-Kirchhoff stiffness)";
      return s.str();
    }

    template <int dim>
    Tensor<1, dim>
    ImmersedPart<dim>::momentum(const TrilinosWrappers::MPI::Vector &U) const
    {
      const double *w = momentum_weights.trilinos_vector()[0],
                   *u = U.trilinos_vector()[0];
      Tensor<1, dim> P;
      for (const auto &node : node_owned_lids)
        for (unsigned int c = 0; c < dim; ++c)
          P[c] += w[node[c]] * u[node[c]];
      return fp.density * Utilities::MPI::sum(P, comm);
    }

    template <int dim>
    void
    ImmersedPart<dim>::record()
    {
      Point<dim>   centroid;
      double       J_min    = 0;
      const double measure  = structure_measure(&centroid, &J_min);
      const double enclosed = enclosed_measure();
      max_measure_drift =
        std::max(max_measure_drift,
                 std::abs(measure - initial_measure) / initial_measure);
      if (prm.enclosed_boundary_id >= 0)
        max_enclosed_drift =
          std::max(max_enclosed_drift,
                   std::abs(enclosed - initial_enclosed) / initial_enclosed);
      min_J = std::min(min_J, J_min);
      std::vector<double> row{
        double(n_steps), fluid.time(), measure, enclosed, kinetic_energy()};
      for (unsigned int d = 0; d < dim; ++d)
        row.push_back(centroid[d]);
      for (unsigned int c = 0; c < dim; ++c)
        row.push_back(last_total_force[c]);
      for (unsigned int c = 0; c < dim; ++c)
        row.push_back(last_traction[c]);
      row.push_back(J_min);
      if (probes)
        {
          part.import_ghosts(displacement, ghosted_work);
          probe_displacements = probes->displacements(ghosted_work);
          for (const auto &u : probe_displacements)
            for (unsigned int d = 0; d < dim; ++d)
              row.push_back(u[d]);
        }
      if (Utilities::MPI::this_mpi_process(comm) == 0)
        {
          series.add_row(row);
          if (n_steps % (50 * prm.series_interval) == 0)
            series.flush();
        }
      if (!(J_min > 0))
        stop_run("Coupling: at step " + std::to_string(n_steps) +
                 " the smallest J of the structure is " +
                 std::to_string(J_min) +
                 " <= 0 (inverted elements); reduce Fluid/Time/Time step (the "
                 "series so far is kept)");
    }

    template <int dim>
    void
    ImmersedPart<dim>::write_structure(const unsigned int index)
    {
      if (!sp.write_vtu || !fp.write_vtu)
        return;
      TrilinosWrappers::MPI::Vector u(part.owned, part.relevant, comm),
        v(part.owned, part.relevant, comm);
      part.import_ghosts(displacement, u);
      part.import_ghosts(velocity, v);
      output.write(u,
                   fluid.time(),
                   index,
                   true,
                   1.0,
                   sp.active_tension,
                   {{"velocity", &v}});
    }

    template <int dim>
    void
    ImmersedPart<dim>::add_oscillation_statistics(Summary &s) const
    {
      // the summary key and the series column of the net force and of each
      // probe's displacement
      std::vector<std::pair<std::string, std::string>> columns;
      for (unsigned int d = 0; d < dim; ++d)
        columns.emplace_back(std::string("structure_force_") + "xyz"[d],
                             std::string("force_") + "xyz"[d]);
      for (unsigned int d = 0; d < dim; ++d)
        columns.emplace_back(std::string("structure_traction_") + "xyz"[d],
                             std::string("traction_") + "xyz"[d]);
      for (const auto &probe : sp.probes)
        for (unsigned int d = 0; d < dim; ++d)
          columns.emplace_back(probe.name + "_u" + "xyz"[d],
                               probe.name + "_u" + "xyz"[d]);
      // rank 0 holds the rows; every rank sets the same keys
      std::vector<double> values;
      if (Utilities::MPI::this_mpi_process(comm) == 0)
        for (const auto &column : columns)
          {
            const int time = series.column_index("t"),
                      c    = series.column_index(column.second);
            AssertThrow(time >= 0 && c >= 0,
                        ExcMessage("the series has no column " +
                                   column.second));
            std::vector<double> t, y;
            for (const auto &row : series.all_rows())
              if (row[time] >= prm.average_from)
                {
                  t.push_back(row[time]);
                  y.push_back(row[c]);
                }
            const auto o = oscillation_statistics(t, y);
            values.insert(values.end(), {o.midrange, o.amplitude, o.frequency});
          }
      values = Utilities::MPI::broadcast(comm, values, 0);
      for (unsigned int k = 0; k < columns.size() && 3 * k + 2 < values.size();
           ++k)
        {
          s.set(columns[k].first + "_midrange", values[3 * k]);
          s.set(columns[k].first + "_amplitude", values[3 * k + 1]);
          s.set(columns[k].first + "_frequency", values[3 * k + 2]);
        }
    }

    template <int dim>
    void
    ImmersedPart<dim>::fill_summary(Summary &s) const
    {
      const std::string measure = dim == 2 ? "area" : "volume";
      if (!warning.empty())
        s.set("coupling_warning", warning);
      s.set("structure_nodes", double(Utilities::MPI::sum(nodes.size(), comm)));
      s.set("structure_" + measure + "_initial", initial_measure);
      Point<dim> centroid;
      s.set("structure_" + measure + "_final", structure_measure(&centroid));
      for (unsigned int d = 0; d < dim; ++d)
        s.set(std::string("structure_centroid_") + "xyz"[d] + "_final",
              centroid[d]);
      // the net force of the structure on the fluid at the last step (N; N/m in
      // 2D)
      for (unsigned int d = 0; d < dim; ++d)
        s.set(std::string("structure_force_") + "xyz"[d] + "_final",
              last_total_force[d]);
      if (averaged_time > 0)
        {
          for (unsigned int d = 0; d < dim; ++d)
            {
              s.set(std::string("structure_force_") + "xyz"[d] + "_mean",
                    force_integral[d] / averaged_time);
              s.set(std::string("structure_traction_") + "xyz"[d] + "_mean",
                    traction_integral[d] / averaged_time);
            }
          add_oscillation_statistics(s);
        }
      s.set("structure_" + measure + "_drift_max", max_measure_drift);
      if (excess_mass)
        {
          // kg (kg/m in 2D); the largest distance of the massive copy from the
          // structure, m and in cells
          s.set("excess_mass", excess_mass->total_mass());
          s.set("excess_mass_max_lag", excess_mass->max_lag());
          s.set("excess_mass_max_lag_cells",
                excess_mass->max_lag() / fluid.cell_size());
        }
      if (prm.enclosed_boundary_id >= 0)
        {
          s.set("enclosed_" + measure + "_initial", initial_enclosed);
          s.set("enclosed_" + measure + "_final", enclosed_measure());
          s.set("enclosed_" + measure + "_drift_max", max_enclosed_drift);
        }
      s.set("structure_min_J", min_J);
      // the probes' displacements at the last recorded row (m)
      for (unsigned int i = 0; i < probe_displacements.size(); ++i)
        for (unsigned int d = 0; d < dim; ++d)
          s.set(sp.probes[i].name + "_u" + std::string(1, "xyz"[d]),
                probe_displacements[i][d]);
      s.set("structure_state_checksum", state_checksum());
      if (prm.interaction == "elemental")
        {
          s.set("elemental_points",
                double(Utilities::MPI::sum((unsigned long long)points.X.size(),
                                           comm)));
          if (prm.consistent_mass)
            {
              s.set("elemental_mass_cg_iterations_mean",
                    mass_solves > 0 ? double(mass_cg_iterations) / mass_solves
                                    : 0.0);
              s.set("elemental_mass_preconditioner",
                    mass_solver.uses_factor() ? "factor of the rank's block"
                                              : "diagonal");
            }
        }
      // the net force of the structure on the fluid, relative to the largest
      // nodal load (0 for internal forces: momentum is conserved)
      s.set("structure_net_force_relative_max",
            max_load > 0 ? max_total_force / max_load : 0.0);
    }

#define IFED_INSTANTIATE(dim)                                                  \
  template double ImmersedPart<dim>::structure_measure(Point<dim> *centroid,   \
                                                       double     *smallest_J) \
    const;                                                                     \
  template double         ImmersedPart<dim>::enclosed_measure() const;         \
  template void           ImmersedPart<dim>::setup_momentum_weights();         \
  template double         ImmersedPart<dim>::kinetic_energy() const;           \
  template std::string    ImmersedPart<dim>::instability_diagnosis() const;    \
  template bool           ImmersedPart<dim>::exponential_growth() const;       \
  template std::string    ImmersedPart<dim>::instability_remedy() const;       \
  template Tensor<1, dim> ImmersedPart<dim>::momentum(                         \
    const TrilinosWrappers::MPI::Vector &U) const;                             \
  template void ImmersedPart<dim>::record();                                   \
  template void ImmersedPart<dim>::write_structure(const unsigned int index);  \
  template void ImmersedPart<dim>::add_oscillation_statistics(Summary &s)      \
    const;                                                                     \
  template void ImmersedPart<dim>::fill_summary(Summary &s) const;

    IFED_INSTANTIATE(2)
    IFED_INSTANTIATE(3)
#undef IFED_INSTANTIATE
  } // namespace coupling
} // namespace ifed
