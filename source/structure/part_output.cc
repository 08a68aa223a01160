#include <deal.II/base/mpi.h>

#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping_fe_field.h>

#include <ifed/structure/force.h>
#include <ifed/structure/part_output.h>

#include <fstream>
#include <memory>

namespace ifed
{
  namespace structure
  {
    using namespace dealii;

    template <int dim>
    PartOutput<dim>::PartOutput(const Part<dim>   &part,
                                const std::string &directory,
                                const std::string &base_name)
        : part(part)
        , directory(directory)
        , base_name(base_name)
    {
    }

    template <int dim>
    void
    PartOutput<dim>::write(const TrilinosWrappers::MPI::Vector &u,
                           const double                         time,
                           const unsigned int                   index,
                           const bool                           deformed,
                           const double                         load,
                           const double                         active_tension,
                           const std::vector<NodalField>       &fields,
                           const std::function<void(DataOut<dim> &)> &extra)
    {
      DataOut<dim> data_out;
      data_out.attach_dof_handler(part.dof_handler);
      const std::vector<
        DataComponentInterpretation::DataComponentInterpretation>
        vector(dim, DataComponentInterpretation::component_is_part_of_vector);
      data_out.add_data_vector(u,
                               std::vector<std::string>(dim, "displacement"),
                               DataOut<dim>::type_dof_data,
                               vector);
      for (const auto &field : fields)
        data_out.add_data_vector(*field.values,
                                 std::vector<std::string>(dim, field.name),
                                 DataOut<dim>::type_dof_data,
                                 vector);
      // per cell: the mean J and Cauchy stress, the material, the rank, the
      // mean fibre direction
      const CellFields           cells   = cell_fields(u, load, active_tension);
      const unsigned int         n_cells = part.tria.n_active_cells();
      Vector<float>              material(n_cells), rank(n_cells);
      std::vector<Vector<float>> fibre(3, Vector<float>(n_cells));
      for (const auto &cell : part.local.cells)
        {
          const unsigned int k = cell->active_cell_index();
          material[k]          = cell->material_id();
          rank[k]              = Utilities::MPI::this_mpi_process(part.comm);
          const Tensor<1, 3> f = part.mean_fibre_direction(cell);
          for (unsigned int d = 0; d < 3; ++d)
            fibre[d][k] = f[d];
        }
      data_out.add_data_vector(cells.J, "J");
      const char *stress_names[6] = {"stress_xx",
                                     "stress_yy",
                                     "stress_zz",
                                     "stress_xy",
                                     "stress_xz",
                                     "stress_yz"};
      for (unsigned int s = 0; s < 6; ++s)
        if (dim == 3 || s <= 3)
          data_out.add_data_vector(cells.stress[s], stress_names[s]);
      data_out.add_data_vector(material, "material_id");
      data_out.add_data_vector(rank, "rank");
      for (unsigned int d = 0; d < 3; ++d)
        data_out.add_data_vector(fibre[d], std::string("fibre_") + "xyz"[d]);
      if (extra)
        extra(data_out);
      std::unique_ptr<MappingFEField<dim, dim, TrilinosWrappers::MPI::Vector>>
                                    moved;
      TrilinosWrappers::MPI::Vector chi;
      if (deformed)
        {
          // the deformed configuration: a mapping of the positions X + u
          TrilinosWrappers::MPI::Vector x(part.owned, part.comm),
            du(part.owned, part.comm);
          x  = part.reference_position;
          du = u;
          x.add(1.0, du);
          chi.reinit(part.owned, part.relevant, part.comm);
          part.import_ghosts(x, chi);
          moved = std::make_unique<
            MappingFEField<dim, dim, TrilinosWrappers::MPI::Vector>>(
            part.dof_handler, chi);
        }
      data_out.build_patches(deformed ? *moved : *part.mapping,
                             part.parameters.degree);
      const std::string name = data_out.write_vtu_with_pvtu_record(
        directory + "/", base_name, index, part.comm, 4);
      records.emplace_back(time, name);
      if (Utilities::MPI::this_mpi_process(part.comm) == 0)
        {
          std::ofstream pvd(directory + "/" + base_name + ".pvd");
          DataOutBase::write_pvd_record(pvd, records);
        }
    }

    template <int dim>
    typename PartOutput<dim>::CellFields
    PartOutput<dim>::cell_fields(const TrilinosWrappers::MPI::Vector &u,
                                 const double                         load,
                                 const double active_tension) const
    {
      const unsigned int n_cells = part.tria.n_active_cells();
      CellFields         out;
      out.J.reinit(n_cells);
      for (auto &s : out.stress)
        s.reinit(n_cells);
      const unsigned int stress_i[6] = {0, 1, 2, 0, 0, 1},
                         stress_j[6] = {0, 1, 2, 1, 2, 2};
      FEValues<dim>               fev(*part.mapping,
                        *part.fe,
                        part.quadrature(),
                        update_gradients | update_JxW_values);
      std::vector<Tensor<2, dim>> g(part.quadrature().size());
      on_every_rank(part.comm, [&]() {
        for (const auto &cell : part.local.cells)
          {
            fev.reinit(cell);
            fev[FEValuesExtractors::Vector(0)].get_function_gradients(u, g);
            const unsigned int id = cell->material_id();
            const auto        &Gs = part.reference_gradients(cell);
            double             J = 0, V = 0;
            Tensor<2, 3>       J_sigma;
            for (unsigned int q = 0; q < g.size(); ++q)
              {
                const Tensor<2, dim> F = unit_symmetric_tensor<dim>() + g[q];
                Tensor<2, 3>         P, F3 = unit_symmetric_tensor<3>();
                for (unsigned int a = 0; a < dim; ++a)
                  for (unsigned int b = 0; b < dim; ++b)
                    F3[a][b] = F[a][b];
                mesh_stress<dim>(part.material(id),
                                 F,
                                 Gs.empty() ? nullptr : &Gs[q],
                                 part.fibre_frames(cell)[q],
                                 load * part.active_fibre_strain(id),
                                 load * active_tension,
                                 P,
                                 nullptr);
                J_sigma += (P * transpose(F3)) * fev.JxW(q); // J sigma = P F^T
                J += determinant(F) * fev.JxW(q);
                V += fev.JxW(q);
              }
            const unsigned int k = cell->active_cell_index();
            for (unsigned int s = 0; s < 6; ++s)
              out.stress[s][k] = J_sigma[stress_i[s]][stress_j[s]] / J;
            out.J[k] = J / V;
          }
      });
      return out;
    }

    template class PartOutput<2>;
    template class PartOutput<3>;
  } // namespace structure
} // namespace ifed
