// ifed-heart: a structure part (mesh, FE, reference geometry, fibres, mass).
#include <deal.II/base/function_parser.h>
#include <deal.II/base/quadrature_lib.h>

#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_simplex_p.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping_fe.h>
#include <deal.II/fe/mapping_fe_field.h>
#include <deal.II/grid/grid_tools.h>
#include <deal.II/grid/tria_description.h>

#include <ifed/base/collective_error.h>
#include <ifed/base/exceptions.h>
#include <ifed/structure/activation.h>
#include <ifed/structure/land_ellipsoid.h>
#include <ifed/structure/part.h>

#include <cmath>
#include <limits>
#include <sstream>

#include <Epetra_Export.h>
#include <Epetra_Import.h>
#include <Epetra_Vector.h>

namespace ifed
{
  namespace structure
  {
    namespace
    {
      bool
      has_curved_boundary(const StructureParameters &parameters)
      {
        return parameters.degree == 2 && parameters.curved_geometry &&
               (parameters.mesh_source == "lv_ellipsoid" ||
                parameters.mesh_source == "lv_layered" ||
                parameters.mesh_source == "annulus" ||
                parameters.mesh_source == "ring" ||
                parameters.mesh_source == "disk" ||
                parameters.mesh_source == "polar_disk" ||
                parameters.mesh_source == "shell" ||
                parameters.mesh_source == "shell_octant" ||
                parameters.mesh_source == "ball");
      }

      /** x[dof] = component @p c of node @p X moved onto the circle of a
       * boundary face (ids 1, 2) of @p cell that holds the node, if any. */
      template <int dim, typename CellIterator>
      void
      project_node_onto_circle(const StructureParameters     &parameters,
                               const CellIterator            &cell,
                               const Point<dim>              &X,
                               const unsigned int             c,
                               const types::global_dof_index  dof,
                               TrilinosWrappers::MPI::Vector &x)
      {
        for (const auto f : cell->face_indices())
          {
            // annulus: nodes on the inner (1) and outer (2)
            // circle
            const auto face = cell->face(f);
            if (!face->at_boundary() || face->boundary_id() < 1 ||
                face->boundary_id() > 2)
              continue;
            const Tensor<1, 2> e = face->vertex(1) - face->vertex(0),
                               w = X - face->vertex(0);
            if (std::abs(e[0] * w[1] - e[1] * w[0]) > 1e-8 * e.norm_square())
              continue;
            const double R = parameters.annulus_radii[face->boundary_id() - 1] *
                             parameters.length_unit;
            const Point<dim> O(parameters.annulus_centre[0] *
                                 parameters.length_unit,
                               parameters.annulus_centre[1] *
                                 parameters.length_unit);
            x[dof] = O[c] + (X[c] - O[c]) * R / (X - O).norm();
            break;
          }
      }

      /** The same onto the sphere or Land ellipsoid of an endo- or
       * epicardial face of @p cell. */
      template <int dim, typename CellIterator>
      void
      project_node_onto_surface(const StructureParameters     &parameters,
                                const CellIterator            &cell,
                                const Point<dim>              &X,
                                const unsigned int             c,
                                const types::global_dof_index  dof,
                                TrilinosWrappers::MPI::Vector &x)
      {
        for (const auto f : cell->face_indices())
          {
            const auto face = cell->face(f);
            if (!face->at_boundary())
              continue;
            const unsigned int id = face->boundary_id();
            if (id != parameters.endo_id && id != parameters.epi_id)
              continue;
            // Is node X on face f? (FiniteElement::
            // has_support_on_face() is not reliable for
            // FESystem(FE_SimplexP) in 9.4.1: test
            // geometrically.)
            const Tensor<1, 3> nrm =
              cross_product_3d(face->vertex(1) - face->vertex(0),
                               face->vertex(2) - face->vertex(0));
            if (std::abs(nrm * (X - face->vertex(0))) >
                1e-8 * nrm.norm() * face->diameter())
              continue;
            if (parameters.mesh_source == "shell" ||
                parameters.mesh_source == "shell_octant" ||
                parameters.mesh_source == "ball")
              {
                // the inner (endo id) or outer sphere
                const double R =
                  parameters.annulus_radii[id == parameters.endo_id ? 0 : 1] *
                  parameters.length_unit;
                Point<dim> O;
                for (unsigned int d = 0; d < dim; ++d)
                  O[d] = parameters.annulus_centre[d] * parameters.length_unit;
                x[dof] = O[c] + (X[c] - O[c]) * R / (X - O).norm();
                break;
              }
            const double t = id == parameters.endo_id ? 0.0 : 1.0;
            x[dof] = land_ellipsoid::project(X, t, parameters.cavity_base)[c];
            break;
          }
      }
    } // namespace

    template <int dim>
    Part<dim>::Part(const StructureParameters &parameters, const MPI_Comm comm)
        : parameters(parameters)
        , comm(comm)
        , tria(comm)
    {
      for (const auto &m : parameters.materials)
        {
          materials.emplace(m.first, Material(m.second));
          // for the mean-dilatation and mixed formulations: the law without
          // U(J), which they add per element or through the pressure
          MaterialParameters isochoric = m.second;
          isochoric.beta               = 0;
          isochoric_materials.emplace(m.first, Material(isochoric));
        }
      set_time(parameters.active_strain_time >= 0
                 ? parameters.active_strain_time
                 : 0.0);
    }

    template <int dim>
    Part<dim>::~Part()
    {
      dof_handler.clear();
    }

    template <int dim>
    void
    Part<dim>::set_time(const double t)
    {
      current_time = t;
      // prestrain plus the activation waveform (only when the scene has an
      // active-strain time, or a time loop sets it)
      for (const auto &m : parameters.materials)
        {
          double g = m.second.prestrain_gamma_f;
          if (parameters.active_strain_time >= 0 &&
              m.second.activation != "none")
            g += ActivationWaveform::chamber(m.second.activation).gamma_f(t);
          gamma_f[m.first] = g;
        }
    }

    template <int dim>
    Quadrature<dim>
    Part<dim>::nodal_quadrature(const unsigned int degree)
    {
      const FE_SimplexP<dim>         fe(degree);
      const std::vector<Point<dim>> &points     = fe.get_unit_support_points();
      const double                   measure    = dim == 2 ? 0.5 : 1.0 / 6.0;
      const unsigned int             n_vertices = dim + 1;
      std::vector<double>            weights(points.size());
      for (unsigned int i = 0; i < points.size(); ++i)
        {
          const bool vertex =
            i < n_vertices; // FE_SimplexP numbers vertices first
          double fraction;
          if (degree == 1)
            fraction = 1.0 / n_vertices;
          else
            fraction = dim == 2 ? (vertex ? 1.0 / 19 : 16.0 / 57)
                                : (vertex ? 1.0 / 32 : 7.0 / 48);
          weights[i] = fraction * measure;
        }
      return Quadrature<dim>(points, weights);
    }

    template <int dim>
    void
    Part<dim>::setup(const Triangulation<dim> &serial)
    {
      {
        Triangulation<dim> copy;
        copy.copy_triangulation(serial);
        GridTools::partition_triangulation(
          Utilities::MPI::n_mpi_processes(comm), copy);
        const auto description = TriangulationDescription::Utilities::
          create_description_from_triangulation(copy, comm);
        tria.create_triangulation(description);
      }
      fe = std::make_unique<FESystem<dim>>(FE_SimplexP<dim>(parameters.degree),
                                           dim);
      dof_handler.reinit(tria);
      dof_handler.distribute_dofs(*fe);
      owned = dof_handler.locally_owned_dofs();
      DoFTools::extract_locally_relevant_dofs(dof_handler, relevant);
      component.resize(fe->n_dofs_per_cell());
      for (unsigned int i = 0; i < component.size(); ++i)
        component[i] = fe->system_to_component_index(i).first;
      cell_quadrature =
        std::make_unique<QGaussSimplex<dim>>(parameters.quadrature_points);
      boundary_quadrature =
        std::make_unique<QGaussSimplex<dim - 1>>(parameters.quadrature_points);
      setup_reference_position();
      setup_fibres();
      setup_lumped_mass();
      setup_reference_gradients();
      setup_local_indices();
    }

    template <int dim>
    void
    Part<dim>::setup_local_indices()
    {
      // FESystem of one base element numbers a cell's DoFs node by node
      for (unsigned int a = 0; a < fe->n_dofs_per_cell() / dim; ++a)
        for (unsigned int c = 0; c < dim; ++c)
          AssertThrow(fe->component_to_system_index(c, a) == a * dim + c,
                      ExcInternalError());
      const Epetra_BlockMap &map = reference_position.trilinos_partitioner();
      std::vector<types::global_dof_index> ind(fe->n_dofs_per_cell());
      local.cells.clear();
      local.cell_dofs.clear();
      for (const auto &cell : dof_handler.active_cell_iterators())
        if (cell->is_locally_owned())
          {
            local.cells.push_back(cell);
            cell->get_dof_indices(ind);
            for (const auto i : ind)
              local.cell_dofs.push_back(
                map.LID(static_cast<TrilinosWrappers::types::int_type>(i)));
          }
      const TrilinosWrappers::MPI::Vector owned_layout(owned, comm);
      owned_to_ghosted =
        std::make_unique<Epetra_Import>(map,
                                        owned_layout.trilinos_partitioner());
      ghosted_to_owned =
        std::make_unique<Epetra_Export>(map,
                                        owned_layout.trilinos_partitioner());
    }

    template <int dim>
    void
    Part<dim>::import_ghosts(const TrilinosWrappers::MPI::Vector &owned_vector,
                             TrilinosWrappers::MPI::Vector       &ghosted) const
    {
      // Epetra checks both layouts against the plan (on every rank alike)
      const int error =
        ghosted.trilinos_vector().Import(owned_vector.trilinos_vector(),
                                         *owned_to_ghosted,
                                         Insert);
      AssertThrow(error == 0,
                  ExcMessage("Part::import_ghosts: the vectors must have the "
                             "part's owned and ghosted layouts (Epetra "
                             "error " +
                             std::to_string(error) + ")"));
    }

    template <int dim>
    void
    Part<dim>::export_sums(const Epetra_Vector           &ghosted_sums,
                           TrilinosWrappers::MPI::Vector &owned_vector) const
    {
      owned_vector.trilinos_vector().PutScalar(0.0);
      const int error = owned_vector.trilinos_vector().Export(ghosted_sums,
                                                              *ghosted_to_owned,
                                                              Add);
      AssertThrow(
        error == 0,
        ExcMessage(
          "Part::export_sums: the vector must have the part's owned layout"));
    }

    template <int dim>
    void
    Part<dim>::setup_reference_position()
    {
      // X in the displacement space: the straight simplices, with (3D, P2)
      // the nodes on the Land ellipsoid's endo- and epicardium moved onto the
      // exact surfaces.
      const MappingFE<dim>  linear_mapping(FE_SimplexP<dim>(1));
      const Quadrature<dim> support(fe->get_unit_support_points());
      FEValues<dim> fev(linear_mapping, *fe, support, update_quadrature_points);
      const bool    curve = has_curved_boundary(parameters);
      TrilinosWrappers::MPI::Vector        x(owned, comm);
      std::vector<types::global_dof_index> ind(fe->n_dofs_per_cell());
      // Two passes over owned and ghost cells (every cell that shares an
      // owned DoF): the straight positions first, then the projected ones of
      // the nodes on curved faces, so that a node on a curved face is not
      // reset by a cell that only touches it through an edge.
      for (const bool project : {false, true})
        {
          if (project && !curve)
            break;
          for (const auto &cell : dof_handler.active_cell_iterators())
            if (cell->is_locally_owned() || cell->is_ghost())
              {
                fev.reinit(cell);
                cell->get_dof_indices(ind);
                for (unsigned int i = 0; i < fe->n_dofs_per_cell(); ++i)
                  {
                    if (!owned.is_element(ind[i]))
                      continue;
                    const unsigned int c = component[i];
                    const Point<dim>  &X = fev.quadrature_point(i);
                    if (!project)
                      {
                        x[ind[i]] = X[c];
                        continue;
                      }
                    if constexpr (dim == 2)
                      project_node_onto_circle(
                        parameters, cell, X, c, ind[i], x);
                    else
                      project_node_onto_surface(
                        parameters, cell, X, c, ind[i], x);
                  }
              }
        }
      x.compress(VectorOperation::insert);
      reference_position.reinit(owned, relevant, comm);
      reference_position = x;
      mapping            = std::make_unique<
        MappingFEField<dim, dim, TrilinosWrappers::MPI::Vector>>(
        dof_handler, reference_position);
    }

    template <int dim>
    void
    Part<dim>::setup_fibres()
    {
      if constexpr (dim == 3)
        fibres.compute(
          parameters, dof_handler, *mapping, *cell_quadrature, comm);
      else
        {
          require(
            parameters.fibre_rule == "constant",
            "Structure/Fibres/Rule = " + parameters.fibre_rule +
              ": a 2D structure has constant fibres only (Rule = constant)");
          // orthonormalised like the 3D constant rule: f, then s without its f
          // part
          FibreFrame frame;
          frame.f =
            parameters.fibre_direction / parameters.fibre_direction.norm();
          frame.s = parameters.sheet_direction -
                    (parameters.sheet_direction * frame.f) * frame.f;
          frame.s /= frame.s.norm();
          frame.n = cross_product_3d(frame.f, frame.s);
          frames.assign(tria.n_active_cells(),
                        std::vector<FibreFrame>(cell_quadrature->size(),
                                                frame));
        }
    }

    template <int dim>
    void
    Part<dim>::setup_reference_gradients()
    {
      if (parameters.reference_gradient.empty())
        return;
      const std::string        where = "Structure/Mesh/Reference gradient";
      std::vector<std::string> rows =
        Utilities::split_string_list(parameters.reference_gradient, ';');
      require(rows.size() == dim * dim,
              where + ": needs " + std::to_string(dim * dim) +
                " expressions separated by ';' (row by row), got " +
                std::to_string(rows.size()));
      gradient_function = std::make_unique<FunctionParser<dim>>(dim * dim);
      try
        {
          gradient_function->initialize(dim == 2 ? "x,y" : "x,y,z",
                                        rows,
                                        std::map<std::string, double>{
                                          {"pi", numbers::PI}});
        }
      catch (...)
        {
          throw InputError(
            where + ": cannot parse <" + parameters.reference_gradient +
            "> as expressions in x, y" + (dim == 3 ? ", z" : ""));
        }
      FEValues<dim> fev(*mapping,
                        *fe,
                        *cell_quadrature,
                        update_quadrature_points);
      gradients.assign(tria.n_active_cells(), {});
      std::string bad; // this rank's first point with det G <= 0
      for (const auto &cell : dof_handler.active_cell_iterators())
        if (cell->is_locally_owned() && bad.empty())
          {
            fev.reinit(cell);
            auto &G = gradients[cell->active_cell_index()];
            G       = reference_gradients_at(fev.get_quadrature_points());
            for (unsigned int q = 0; q < fev.n_quadrature_points; ++q)
              {
                const Point<dim> X =
                  fev.quadrature_point(q) / parameters.length_unit;
                if (!(determinant(G[q]) > 0) ||
                    !std::isfinite(determinant(G[q])))
                  {
                    std::ostringstream m;
                    m << where << ": det G = " << determinant(G[q])
                      << " at the mesh point (" << X
                      << "); G must be invertible and keep the orientation "
                         "(det G > 0)";
                    bad = m.str();
                    break;
                  }
              }
          }
      throw_on_every_rank<InputError>(bad, comm);
    }

    template <int dim>
    std::vector<Tensor<2, dim>>
    Part<dim>::reference_gradients_at(const std::vector<Point<dim>> &X) const
    {
      std::vector<Tensor<2, dim>> G;
      if (!gradient_function)
        return G;
      G.resize(X.size());
      Vector<double> value(dim * dim);
      for (std::size_t q = 0; q < X.size(); ++q)
        {
          // the expressions are in the mesh's length unit
          gradient_function->vector_value(X[q] / parameters.length_unit, value);
          for (unsigned int a = 0; a < dim; ++a)
            for (unsigned int b = 0; b < dim; ++b)
              G[q][a][b] = value(a * dim + b);
        }
      return G;
    }

    template <int dim>
    void
    Part<dim>::setup_lumped_mass()
    {
      assemble_cell_sums(
        nodal_quadrature(parameters.degree),
        [&](const auto &, const FEValues<dim> &fev, Vector<double> &local) {
          for (unsigned int i = 0; i < local.size(); ++i)
            for (unsigned int q = 0; q < fev.n_quadrature_points; ++q)
              local(i) +=
                std::pow(fev.shape_value_component(i, q, component[i]), 2) *
                fev.JxW(q);
        },
        lumped_mass);
    }

    template <int dim>
    void
    Part<dim>::assemble_cell_sums(
      const Quadrature<dim> &rule,
      const std::function<
        void(const typename DoFHandler<dim>::active_cell_iterator &,
             const FEValues<dim, dim> &,
             Vector<double> &)>     &cell_term,
      TrilinosWrappers::MPI::Vector &v) const
    {
      FEValues<dim> fev(*mapping, *fe, rule, update_values | update_JxW_values);
      Vector<double>                       local(fe->n_dofs_per_cell());
      std::vector<types::global_dof_index> ind(fe->n_dofs_per_cell());
      v.reinit(owned, comm);
      for (const auto &cell : dof_handler.active_cell_iterators())
        if (cell->is_locally_owned())
          {
            fev.reinit(cell);
            local = 0;
            cell_term(cell, fev, local);
            cell->get_dof_indices(ind);
            v.add(ind, local);
          }
      v.compress(VectorOperation::add);
    }

    template <int dim>
    typename Part<dim>::DeformedMeasure
    Part<dim>::deformed_measure(const TrilinosWrappers::MPI::Vector &u) const
    {
      FEValues<dim>               fev(*mapping,
                        *fe,
                        quadrature(),
                        update_values | update_gradients | update_JxW_values |
                          update_quadrature_points);
      std::vector<Tensor<2, dim>> g(quadrature().size());
      std::vector<Tensor<1, dim>> v(quadrature().size());
      double         V = 0, J_min = std::numeric_limits<double>::max();
      Tensor<1, dim> first_moment;
      for (const auto &cell : dof_handler.active_cell_iterators())
        if (cell->is_locally_owned())
          {
            fev.reinit(cell);
            fev[FEValuesExtractors::Vector(0)].get_function_gradients(u, g);
            fev[FEValuesExtractors::Vector(0)].get_function_values(u, v);
            for (unsigned int q = 0; q < g.size(); ++q)
              {
                const double J =
                  determinant(unit_symmetric_tensor<dim>() + g[q]);
                const double dV = J * fev.JxW(q);
                J_min           = std::min(J_min, J);
                V += dV;
                first_moment += (fev.quadrature_point(q) + v[q]) * dV;
              }
          }
      DeformedMeasure m;
      m.measure = Utilities::MPI::sum(V, comm);
      for (unsigned int d = 0; d < dim; ++d)
        m.centroid[d] = Utilities::MPI::sum(first_moment[d], comm) / m.measure;
      m.min_J = Utilities::MPI::min(J_min, comm);
      return m;
    }

    template class Part<2>;
    template class Part<3>;
  } // namespace structure
} // namespace ifed
