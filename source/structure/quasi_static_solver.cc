// ifed-heart: quasi-static Newton-Krylov solver.
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/base/timer.h>

#include <deal.II/dofs/dof_tools.h>

#include <deal.II/fe/fe_simplex_p.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping_fe.h>
#include <deal.II/fe/mapping_fe_field.h>

#include <deal.II/grid/grid_tools.h>
#include <deal.II/grid/tria_description.h>

#include <deal.II/lac/solver_cg.h>
#include <deal.II/lac/solver_control.h>
#include <deal.II/lac/solver_gmres.h>
#include <deal.II/lac/trilinos_precondition.h>
#include <deal.II/lac/trilinos_solver.h>
#include <deal.II/lac/trilinos_sparsity_pattern.h>

#include <deal.II/numerics/data_out.h>
#include <deal.II/numerics/vector_tools.h>

#include <ifed/base/exceptions.h>
#include <ifed/base/units.h>
#include <ifed/structure/activation.h>
#include <ifed/structure/mesh.h>
#include <ifed/structure/quasi_static_solver.h>

#include <Amesos.h>
#include <Amesos_BaseSolver.h>
#include <Epetra_CrsMatrix.h>
#include <Epetra_LinearProblem.h>
#include <Epetra_MultiVector.h>
#include <Teuchos_ParameterList.hpp>

#include <fstream>
#include <iomanip>
#include <limits>

namespace ifed
{
  namespace structure
  {
    namespace
    {
      const double nan = std::numeric_limits<double>::quiet_NaN();

      /** Unit-cell coordinates of @p x in the straight tet of @p cell. */
      Point<3>
      affine_unit_point(const Triangulation<3>::cell_iterator &cell,
                        const Point<3>                        &x)
      {
        Tensor<2, 3> M;
        for (unsigned int k = 0; k < 3; ++k)
          for (unsigned int d = 0; d < 3; ++d)
            M[d][k] = cell->vertex(k + 1)[d] - cell->vertex(0)[d];
        const Tensor<1, 3> xi = invert(M) * (x - cell->vertex(0));
        return Point<3>(xi);
      }

      bool
      inside_unit_tet(const Point<3> &xi, const double tol)
      {
        return xi[0] >= -tol && xi[1] >= -tol && xi[2] >= -tol &&
               xi[0] + xi[1] + xi[2] <= 1 + tol;
      }

      /**
       * Right preconditioner of the mixed saddle-point system
       * [A B^T; B C] (displacement u, scaled pressure q): the block upper
       * triangle [A B^T; 0 S] with S = C - B A^-1 B^T approximated by
       * -Ŝ, Ŝ the weighted pressure mass matrix (solved by CG + Jacobi to
       * 1e-3), and A^-1 by one ML AMG V-cycle on the displacement block.
       * The system vectors hold the owned displacement entries, then the
       * owned pressure entries.
       */
      class BlockTriangularPreconditioner
      {
      public:
        BlockTriangularPreconditioner(
          const TrilinosWrappers::SparseMatrix    &system,
          const TrilinosWrappers::PreconditionAMG &amg,
          const TrilinosWrappers::SparseMatrix    &schur,
          const IndexSet                          &system_owned,
          const IndexSet                          &u_owned,
          const IndexSet                          &p_owned,
          const MPI_Comm                           comm)
          : system(system)
          , amg(amg)
          , schur(schur)
          , n_u(u_owned.n_elements())
          , x(system_owned, comm)
          , y(system_owned, comm)
          , ru(u_owned, comm)
          , zu(u_owned, comm)
          , rp(p_owned, comm)
          , zp(p_owned, comm)
        {
          jacobi.initialize(schur);
        }

        void
        vmult(TrilinosWrappers::MPI::Vector       &dst,
              const TrilinosWrappers::MPI::Vector &src) const
        {
          // z_q = -Ŝ^-1 r_q
          std::copy(src.begin() + n_u, src.end(), rp.begin());
          zp = 0;
          ReductionControl control(200, 1e-300, 1e-3, false, false);
          SolverCG<TrilinosWrappers::MPI::Vector> cg(control);
          cg.solve(schur, zp, rp, jacobi);
          zp *= -1.0;
          // z_u = A^-1 (r_u - B^T z_q)
          x = 0;
          std::copy(zp.begin(), zp.end(), x.begin() + n_u);
          system.vmult(y, x);
          std::copy(src.begin(), src.begin() + n_u, ru.begin());
          std::transform(ru.begin(), ru.end(), y.begin(), ru.begin(),
                         [](const double a, const double b) { return a - b; });
          amg.vmult(zu, ru);
          std::copy(zu.begin(), zu.end(), dst.begin());
          std::copy(zp.begin(), zp.end(), dst.begin() + n_u);
        }

      private:
        const TrilinosWrappers::SparseMatrix     &system;
        const TrilinosWrappers::PreconditionAMG  &amg;
        const TrilinosWrappers::SparseMatrix     &schur;
        TrilinosWrappers::PreconditionJacobi      jacobi;
        const std::size_t                         n_u;
        mutable TrilinosWrappers::MPI::Vector     x, y, ru, zu, rp, zp;
      };
    } // namespace

    QuasiStaticSolver::QuasiStaticSolver(const StructureParameters &parameters,
                                         const MPI_Comm             comm,
                                         ConditionalOStream        &log)
      : parameters(parameters)
      , comm(comm)
      , log(log)
      , tria(comm)
    {
      for (const auto &m : parameters.materials)
        {
          materials.emplace(m.first, Material(m.second));
          // mean dilatation: the pointwise law without U(J), which is added
          // per element in assemble()
          MaterialParameters isochoric = m.second;
          isochoric.beta               = 0;
          isochoric_materials.emplace(m.first, Material(isochoric));
          // Fibre active strain of this material at full load: prestrain
          // plus the activation waveform at the scene's time.
          double gamma_f = m.second.prestrain_gamma_f;
          if (parameters.active_strain_time >= 0 &&
              m.second.activation != "none")
            gamma_f += ActivationWaveform::chamber(m.second.activation)
                         .gamma_f(parameters.active_strain_time);
          full_load_gamma_f[m.first] = gamma_f;
        }
    }

    QuasiStaticSolver::~QuasiStaticSolver()
    {
      pressure_dof_handler.clear();
      dof_handler.clear();
    }

    void
    QuasiStaticSolver::setup()
    {
      Timer timer;
      {
        Triangulation<3> serial;
        build_serial_mesh(parameters, parameters.output_directory, comm, serial);
        check_mesh_against_parameters(serial,
                                      parameters,
                                      parameters.mesh_source == "beam" || parameters.mesh_source == "lv_layered" ?
                                        parameters.mesh_source :
                                        parameters.mesh_file);
        GridTools::partition_triangulation(
          Utilities::MPI::n_mpi_processes(comm), serial);
        const auto description =
          TriangulationDescription::Utilities::create_description_from_triangulation(
            serial, comm);
        tria.create_triangulation(description);
      }
      fe = std::make_unique<FESystem<3>>(FE_SimplexP<3>(parameters.degree), 3);
      dof_handler.reinit(tria);
      dof_handler.distribute_dofs(*fe);
      owned = dof_handler.locally_owned_dofs();
      DoFTools::extract_locally_relevant_dofs(dof_handler, relevant);
      system_owned    = owned;
      system_relevant = relevant;
      mixed           = parameters.mixed_pressure;
      if (mixed)
        {
          pressure_fe = std::make_unique<FE_SimplexP<3>>(1);
          pressure_dof_handler.reinit(tria);
          pressure_dof_handler.distribute_dofs(*pressure_fe);
          pressure_owned = pressure_dof_handler.locally_owned_dofs();
          DoFTools::extract_locally_relevant_dofs(pressure_dof_handler,
                                                  pressure_relevant);
          const types::global_dof_index n_u = dof_handler.n_dofs();
          const types::global_dof_index n_p = pressure_dof_handler.n_dofs();
          system_owned = IndexSet(n_u + n_p);
          system_owned.add_indices(owned);
          system_owned.add_indices(pressure_owned, n_u);
          system_relevant = IndexSet(n_u + n_p);
          system_relevant.add_indices(relevant);
          system_relevant.add_indices(pressure_relevant, n_u);
          // The Newton unknown is q = p / pressure_scale with pressure_scale
          // = mu / h (mu: the smallest shear modulus, h: the mean cell size),
          // so that q is a length like u and the pressure rows of the
          // residual are forces like the displacement rows: norms, the line
          // search and the Krylov tolerance then weigh both blocks alike.
          double volume = 0;
          for (const auto &cell : tria.active_cell_iterators())
            if (cell->is_locally_owned())
              {
                Tensor<2, 3> M;
                for (unsigned int k = 0; k < 3; ++k)
                  for (unsigned int d = 0; d < 3; ++d)
                    M[k][d] = cell->vertex(k + 1)[d] - cell->vertex(0)[d];
                volume += std::abs(determinant(M)) / 6.0;
              }
          volume = Utilities::MPI::sum(volume, comm);
          double mu = std::numeric_limits<double>::max();
          for (const auto &m : parameters.materials)
            mu = std::min(mu, m.second.shear_modulus());
          const double h =
            std::cbrt(volume / double(tria.n_global_active_cells()));
          pressure_scale = mu / h;
        }

      setup_geometry();
      setup_system();

      const QGaussSimplex<3> quad(parameters.quadrature_points);
      fibres.compute(parameters, dof_handler, *mapping, quad, comm);
      if (!parameters.fibre_file.empty())
        fibres.write_csv(parameters.output_directory + "/" +
                           parameters.fibre_file,
                         dof_handler,
                         comm);

      if (parameters.active_strain_time >= 0)
        log << "Active strain at t = " << parameters.active_strain_time
            << " s\n";

      // The reference residual: the full external load at u = 0.
      solution = 0;
      if (mixed)
        pressure = 0;
      TrilinosWrappers::MPI::Vector zero(system_owned, comm);
      reference_residual = residual_norm(zero, 1.0);
      if (!(reference_residual > 0))
        reference_residual = 1.0;
      setup_seconds = timer.wall_time();

      log << "Structure: " << tria.n_global_active_cells() << " tetrahedra, P"
          << parameters.degree << ", " << dof_handler.n_dofs() << " DoFs on "
          << Utilities::MPI::n_mpi_processes(comm) << " rank(s), "
          << QGaussSimplex<3>(parameters.quadrature_points).size()
          << " quadrature points per cell"
          << (mixed ? ", mixed Taylor-Hood P2-P1 with " +
                        std::to_string(pressure_dof_handler.n_dofs()) +
                        " pressure DoFs" :
                      std::string())
          << (parameters.degree == 2 && parameters.curved_geometry &&
                  (parameters.mesh_source == "lv_ellipsoid" || parameters.mesh_source == "lv_layered") ?
                ", curved P2 geometry" :
                "")
          << "\n";

      step_series = CsvSeries(parameters.output_directory + "/load_steps.csv",
                              {"step",
                               "load",
                               "newton_iterations",
                               "linear_iterations",
                               "residual",
                               "wall_seconds"});
      std::vector<std::string> cols = {"load", "cavity_volume_ml"};
      for (const auto &p : parameters.probes)
        for (const char *c : {"_x_mm", "_y_mm", "_z_mm"})
          cols.push_back(p.name + c);
      level_series =
        CsvSeries(parameters.output_directory + "/load_levels.csv", cols);
    }

    void
    QuasiStaticSolver::setup_geometry()
    {
      // Position field X (the reference geometry) in the displacement space:
      // the straight tets, with the P2 nodes of the Land ellipsoid's endo- and
      // epicardium moved onto the exact surfaces.
      const MappingFE<3>       linear_mapping(FE_SimplexP<3>(1));
      const Quadrature<3>      support(fe->get_unit_support_points());
      FEValues<3>              fev(linear_mapping,
                      *fe,
                      support,
                      update_quadrature_points);
      const bool curve = parameters.degree == 2 &&
                         parameters.curved_geometry &&
                         (parameters.mesh_source == "lv_ellipsoid" || parameters.mesh_source == "lv_layered");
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
                    const unsigned int c =
                      fe->system_to_component_index(i).first;
                    Point<3> X = fev.quadrature_point(i);
                    if (!project)
                      {
                        x[ind[i]] = X[c];
                        continue;
                      }
                    for (const auto f : cell->face_indices())
                      {
                        if (!cell->face(f)->at_boundary())
                          continue;
                        // Is node i on face f? (FiniteElement::
                        // has_support_on_face() is not reliable for
                        // FESystem(FE_SimplexP) in 9.4.1: test geometrically.)
                        const auto         face = cell->face(f);
                        const Tensor<1, 3> nrm  = cross_product_3d(
                          face->vertex(1) - face->vertex(0),
                          face->vertex(2) - face->vertex(0));
                        if (std::abs(nrm * (X - face->vertex(0))) >
                            1e-8 * nrm.norm() * face->diameter())
                          continue;
                        const unsigned int id = cell->face(f)->boundary_id();
                        if (id != parameters.endo_id && id != parameters.epi_id)
                          continue;
                        const bool   endo = (id == parameters.endo_id);
                        const double a    = (endo ? 7.0 : 10.0) * units::mm;
                        const double cz   = (endo ? 17.0 : 20.0) * units::mm;
                        const double rho2 = X[0] * X[0] + X[1] * X[1];
                        if (std::abs(X[2] - parameters.cavity_base) < 1e-9 * cz)
                          {
                            // On the base ring: stay in the base plane.
                            const double target =
                              a * std::sqrt(1 - X[2] * X[2] / (cz * cz));
                            const double s = target / std::sqrt(rho2);
                            X[0] *= s;
                            X[1] *= s;
                          }
                        else
                          X *= 1.0 / std::sqrt(rho2 / (a * a) +
                                               X[2] * X[2] / (cz * cz));
                        x[ind[i]] = X[c];
                        break;
                      }
                  }
              }
        }
      x.compress(VectorOperation::insert);
      position.reinit(owned, relevant, comm);
      position = x;
      mapping = std::make_unique<MappingFEField<3, 3, TrilinosWrappers::MPI::Vector>>(
        dof_handler, position);
    }

    void
    QuasiStaticSolver::setup_system()
    {
      constraints.clear();
      constraints.reinit(system_relevant);
      for (const auto &d : parameters.dirichlet)
        {
          const ComponentMask mask(
            std::vector<bool>(d.second.begin(), d.second.end()));
          VectorTools::interpolate_boundary_values(
            *mapping, dof_handler, d.first, Functions::ZeroFunction<3>(3),
            constraints, mask);
        }
      constraints.close();
      const unsigned int rank = Utilities::MPI::this_mpi_process(comm);
      const bool         amg  = parameters.linear_solver != "direct";
      // a matrix on one DoFHandler with the sparsity of its cells' couplings
      const auto reinit_matrix = [&](TrilinosWrappers::SparseMatrix   &A,
                                     const DoFHandler<3>              &dh,
                                     const IndexSet                   &dh_owned,
                                     const IndexSet                   &dh_relevant,
                                     const AffineConstraints<double>  &dh_constraints) {
        TrilinosWrappers::SparsityPattern sp(dh_owned, dh_owned, dh_relevant, comm);
        DoFTools::make_sparsity_pattern(dh, sp, dh_constraints, false, rank);
        sp.compress();
        A.reinit(sp);
      };
      if (!mixed || amg)
        reinit_matrix(mixed ? displacement_matrix : matrix, dof_handler, owned, relevant, constraints);
      if (mixed)
        {
          // the whole saddle-point matrix [K_uu K_uq; K_qu K_qq]
          TrilinosWrappers::SparsityPattern    sp(system_owned,
                                               system_owned,
                                               system_relevant,
                                               comm);
          std::vector<types::global_dof_index> ind(fe->n_dofs_per_cell()),
            pind(pressure_fe->n_dofs_per_cell()), all(ind.size() + pind.size());
          for (const auto &cell : dof_handler.active_cell_iterators())
            if (cell->is_locally_owned())
              {
                cell->get_dof_indices(ind);
                pressure_cell(cell)->get_dof_indices(pind);
                system_dof_indices(ind, pind, all);
                constraints.add_entries_local_to_global(all, sp, false);
              }
          sp.compress();
          matrix.reinit(sp);
          if (amg)
            reinit_matrix(schur_matrix, pressure_dof_handler, pressure_owned, pressure_relevant,
                          AffineConstraints<double>());
          pressure.reinit(pressure_owned, pressure_relevant, comm);
        }
      rhs.reinit(system_owned, comm);
      solution.reinit(owned, relevant, comm);
      if (mixed && !amg)
        return; // the rigid-body modes are for AMG on the displacement block

      // Near-null space of elasticity for ML, built once from the reference
      // geometry: 3 translations and 3 rotations.
      DoFTools::extract_constant_modes(dof_handler,
                                       ComponentMask(3, true),
                                       constant_modes);
      rigid_body_modes = std::make_unique<Epetra_MultiVector>(
        (mixed ? displacement_matrix : matrix).trilinos_matrix().DomainMap(),
        6);
      Epetra_MultiVector &rbm = *rigid_body_modes;
      const Quadrature<3> support(fe->get_unit_support_points());
      FEValues<3> fev(*mapping, *fe, support, update_quadrature_points);
      std::vector<types::global_dof_index> ind(fe->n_dofs_per_cell());
      for (const auto &cell : dof_handler.active_cell_iterators())
        if (cell->is_locally_owned())
          {
            fev.reinit(cell);
            cell->get_dof_indices(ind);
            for (unsigned int i = 0; i < fe->n_dofs_per_cell(); ++i)
              if (owned.is_element(ind[i]))
                {
                  const unsigned int l = owned.index_within_set(ind[i]);
                  const unsigned int c = fe->system_to_component_index(i).first;
                  const Point<3>    &x = fev.quadrature_point(i);
                  for (unsigned int m = 0; m < 6; ++m)
                    rbm[m][l] = 0;
                  rbm[c][l] = 1;
                  // rotation about e_k, up to sign: (e_k x x)_c
                  const unsigned int c1 = (c + 1) % 3, c2 = (c + 2) % 3;
                  rbm[3 + c2][l] = x[c1];
                  rbm[3 + c1][l] = -x[c2];
                }
          }
    }

    void
    QuasiStaticSolver::assemble(const TrilinosWrappers::MPI::Vector &u,
                                const TrilinosWrappers::MPI::Vector &p_field,
                                const double                         load,
                                const bool                           with_matrix)
    {
      Timer timer;
      const bool amg_blocks =
        mixed && with_matrix && parameters.linear_solver != "direct";
      if (with_matrix)
        matrix = 0;
      if (amg_blocks)
        {
          displacement_matrix = 0;
          schur_matrix        = 0;
        }
      rhs = 0;

      const QGaussSimplex<3> quad(parameters.quadrature_points);
      const QGaussSimplex<2> face_quad(parameters.quadrature_points);
      FEValues<3>     fev(*mapping, *fe, quad, update_gradients | update_JxW_values);
      FEFaceValues<3> ffv(*mapping,
                          *fe,
                          face_quad,
                          update_values | update_gradients |
                            update_normal_vectors | update_JxW_values);
      const FEValuesExtractors::Vector disp(0);
      const unsigned int               n = fe->n_dofs_per_cell();
      // mixed: m pressure DoFs per cell after the n displacement DoFs of
      // the local system
      const unsigned int m = mixed ? pressure_fe->n_dofs_per_cell() : 0;
      FullMatrix<double>               K(n + m, n + m), K_uu(n, n), S(m, m);
      Vector<double>                   r(n + m);
      std::vector<types::global_dof_index> ind(n), pind(m), all(n + m);
      std::vector<double>                  p_local(m);
      // P1 pressure shape functions at the quadrature points (affine in the
      // unit cell, so independent of the mapping)
      std::vector<std::vector<double>> M(m, std::vector<double>(quad.size()));
      for (unsigned int k = 0; k < m; ++k)
        for (unsigned int q = 0; q < quad.size(); ++q)
          M[k][q] = pressure_fe->shape_value(k, quad.point(q));
      const double c = pressure_scale;
      std::vector<Tensor<2, 3>>            grads(quad.size());
      std::vector<Tensor<2, 3>>            fgrads(face_quad.size());
      std::vector<Tensor<1, 3>>            fvals(face_quad.size());
      std::vector<unsigned int>            comp(n);
      for (unsigned int i = 0; i < n; ++i)
        comp[i] = fe->system_to_component_index(i).first;
      std::vector<Tensor<1, 3>> dN(n), dcof(n);
      std::vector<double>       g_q(n), g_md(n);
      // T_ij += s J (a_i a_j - b_ij b_ji) JxW with a_i = F^-T_{c_i} . grad N_i,
      // b_ij = F^-T_{c_i} . grad N_j: s d(J F^-T)/dF [grad N_j] : grad N_i
      // (d(J F^-T)_iA / dF_jB = J (F^-T_iA F^-T_jB - F^-T_iB F^-T_jA))
      const auto add_cofactor_derivative = [&](FullMatrix<double> &T, const double s, const double J,
                                               const Tensor<2, 3> &FinvT, const double JxW) {
        for (unsigned int i = 0; i < n; ++i)
          {
            const double a = FinvT[comp[i]] * dN[i];
            for (unsigned int j = 0; j < n; ++j)
              {
                const double b = FinvT[comp[j]] * dN[j];
                const double e = FinvT[comp[i]] * dN[j], f = FinvT[comp[j]] * dN[i];
                T(i, j) += s * (J * (a * b - e * f) * JxW);
              }
          }
      };
      FullMatrix<double>        G_md(n, n);
      Tensor<2, 3>              P;
      Tensor<4, 3>              A;
      const Tensor<2, 3>        I = unit_symmetric_tensor<3>();
      const double              Ta = load * parameters.active_tension;

      for (const auto &cell : dof_handler.active_cell_iterators())
        if (cell->is_locally_owned())
          {
            fev.reinit(cell);
            fev[disp].get_function_gradients(u, grads);
            const Material &mat = parameters.mean_dilatation || mixed ?
                                    isochoric_materials.at(cell->material_id()) :
                                    materials.at(cell->material_id());
            const MaterialParameters &mp =
              materials.at(cell->material_id()).get_parameters();
            if (mixed)
              {
                pressure_cell(cell)->get_dof_indices(pind);
                for (unsigned int k = 0; k < m; ++k)
                  p_local[k] = p_field(pind[k]);
                if (amg_blocks)
                  S = 0;
              }
            // mean dilatation: V_e, v_e = int J, g_i = int cof F : grad N_i,
            // G_ij = int d(cof F)/dF [grad N_j] : grad N_i
            double V_e = 0, v_e = 0;
            if (parameters.mean_dilatation)
              {
                std::fill(g_md.begin(), g_md.end(), 0.0);
                if (with_matrix)
                  G_md = 0;
              }
            const double    gamma_f =
              load * full_load_gamma_f.at(cell->material_id());
            const auto &frames = fibres.at(cell->active_cell_index());
            K = 0;
            r = 0;
            for (unsigned int q = 0; q < quad.size(); ++q)
              {
                const Tensor<2, 3> F = I + grads[q];
                if (with_matrix)
                  mat.stress_and_tangent(F, frames[q], gamma_f, Ta, P, A);
                else
                  P = mat.stress(F, frames[q], gamma_f, Ta);
                const double JxW = fev.JxW(q);
                for (unsigned int i = 0; i < n; ++i)
                  dN[i] = fev.shape_grad_component(i, q, comp[i]);
                // the volumetric parts of mixed and mean dilatation:
                // J, F^-T and g_q[i] = J F^-T : grad N_i
                double       J = 0;
                Tensor<2, 3> FinvT;
                if (mixed || parameters.mean_dilatation)
                  {
                    J     = determinant(F);
                    FinvT = transpose(invert(F));
                    for (unsigned int i = 0; i < n; ++i)
                      g_q[i] = J * (FinvT[comp[i]] * dN[i]);
                  }
                if (mixed)
                  {
                    // Pi = int W_iso + p J - Beta (exp(p/Beta) - 1): the
                    // internal forces p J F^-T : grad N_i and, scaled by c,
                    // the volume constraint J - exp(p/Beta) = 0 tested with
                    // M_k; the unknown is q = p / c.
                    double p_q = 0;
                    for (unsigned int k = 0; k < m; ++k)
                      p_q += p_local[k] * M[k][q];
                    const double e = std::exp(p_q / mp.beta);
                    for (unsigned int i = 0; i < n; ++i)
                      r(i) -= p_q * g_q[i] * JxW;
                    for (unsigned int k = 0; k < m; ++k)
                      r(n + k) -= c * (J - e) * M[k][q] * JxW;
                    if (with_matrix)
                      {
                        add_cofactor_derivative(K, p_q, J, FinvT, JxW);
                        for (unsigned int i = 0; i < n; ++i)
                          for (unsigned int k = 0; k < m; ++k)
                            {
                              const double b = c * g_q[i] * M[k][q] * JxW;
                              K(i, n + k) += b;
                              K(n + k, i) += b;
                            }
                        // Schur complement model: -c^2 int (exp(p/Beta)/Beta
                        // + 1/mu_t) M_k M_l (K_qq plus the displacement
                        // block's B A^-1 B^T ~ M / mu_t), mu_t the shear
                        // modulus of the isochoric tangent A: for isotropic
                        // A = lambda I x I + 2 mu II, mu = (3 A_abab - A_aabb) / 30;
                        // it follows the stiffening of the law under load
                        // (62 -> 56 iterations per Newton step on problem 2,
                        // h = 4). At least a tenth of the small-strain one.
                        double s1 = 0, s2 = 0;
                        for (unsigned int a1 = 0; a1 < 3; ++a1)
                          for (unsigned int b1 = 0; b1 < 3; ++b1)
                            {
                              s1 += A[a1][b1][a1][b1];
                              s2 += A[a1][a1][b1][b1];
                            }
                        const double mu_t =
                          std::max((3 * s1 - s2) / 30.0, 0.1 * mp.shear_modulus());
                        const double wS = c * c * (e / mp.beta + 1.0 / mu_t);
                        for (unsigned int k = 0; k < m; ++k)
                          for (unsigned int l = 0; l < m; ++l)
                            {
                              K(n + k, n + l) -= c * c * e / mp.beta * M[k][q] *
                                                 M[l][q] * JxW;
                              if (amg_blocks)
                                S(k, l) += wS * M[k][q] * M[l][q] * JxW;
                            }
                      }
                  }
                if (parameters.mean_dilatation)
                  {
                    V_e += JxW;
                    v_e += J * JxW;
                    for (unsigned int i = 0; i < n; ++i)
                      g_md[i] += g_q[i] * JxW;
                    if (with_matrix)
                      add_cofactor_derivative(G_md, 1.0, J, FinvT, JxW);
                  }
                for (unsigned int i = 0; i < n; ++i)
                  {
                    r(i) -= (P[comp[i]] * dN[i]) * JxW;
                    if (with_matrix)
                      for (unsigned int j = 0; j < n; ++j)
                        {
                          double k = 0;
                          for (unsigned int a = 0; a < 3; ++a)
                            for (unsigned int b = 0; b < 3; ++b)
                              k += dN[i][a] * A[comp[i]][a][comp[j]][b] *
                                   dN[j][b];
                          K(i, j) += k * JxW;
                        }
                  }
              }

            if (parameters.mean_dilatation)
              {
                // U(theta) V_e with theta = v_e / V_e, U = beta (theta ln theta - theta + 1):
                // internal force U'(theta) g_i, tangent U''/V_e g_i g_j + U' G_ij
                const double beta  = materials.at(cell->material_id()).get_parameters().beta;
                const double theta = v_e / V_e;
                if (!(theta > 0))
                  throw NonPhysicalDeformation("element volume ratio theta <= 0");
                const double dU = beta * std::log(theta), d2U = beta / theta;
                for (unsigned int i = 0; i < n; ++i)
                  {
                    r(i) -= dU * g_md[i];
                    if (with_matrix)
                      for (unsigned int j = 0; j < n; ++j)
                        K(i, j) += d2U / V_e * g_md[i] * g_md[j] + dU * G_md(i, j);
                  }
              }

            for (const auto f : cell->face_indices())
              if (cell->face(f)->at_boundary())
                {
                  const unsigned int id = cell->face(f)->boundary_id();
                  const auto         pit = parameters.pressure.find(id);
                  const auto         sit = parameters.springs.find(id);
                  if (pit == parameters.pressure.end() &&
                      sit == parameters.springs.end())
                    continue;
                  ffv.reinit(cell, f);
                  ffv[disp].get_function_gradients(u, fgrads);
                  ffv[disp].get_function_values(u, fvals);
                  for (unsigned int q = 0; q < face_quad.size(); ++q)
                    {
                      const Tensor<1, 3> N   = ffv.normal_vector(q);
                      const double       JxW = ffv.JxW(q);
                      if (pit != parameters.pressure.end())
                        {
                          // Follower pressure: traction -p J F^{-T} N.
                          const double       p     = load * pit->second;
                          const Tensor<2, 3> F     = I + fgrads[q];
                          const double       J     = determinant(F);
                          const Tensor<2, 3> FinvT = transpose(invert(F));
                          const Tensor<1, 3> FN    = FinvT * N;
                          // d(J F^{-T} N)[grad phi_j], once per j.
                          if (with_matrix)
                            for (unsigned int j = 0; j < n; ++j)
                              {
                                Tensor<2, 3> G;
                                G[comp[j]] =
                                  ffv.shape_grad_component(j, q, comp[j]);
                                dcof[j] = J * (scalar_product(FinvT, G) * FN -
                                               FinvT * (transpose(G) * FN));
                              }
                          for (unsigned int i = 0; i < n; ++i)
                            {
                              const double Ni =
                                ffv.shape_value_component(i, q, comp[i]);
                              if (Ni == 0)
                                continue;
                              r(i) -= p * J * FN[comp[i]] * Ni * JxW;
                              if (with_matrix)
                                for (unsigned int j = 0; j < n; ++j)
                                  K(i, j) += p * dcof[j][comp[i]] * Ni * JxW;
                            }
                        }
                      if (sit != parameters.springs.end())
                        {
                          const double k  = sit->second;
                          const double un = fvals[q] * N;
                          for (unsigned int i = 0; i < n; ++i)
                            {
                              const double Ni =
                                ffv.shape_value_component(i, q, comp[i]) *
                                N[comp[i]];
                              r(i) -= k * un * Ni * JxW;
                              if (with_matrix)
                                for (unsigned int j = 0; j < n; ++j)
                                  K(i, j) +=
                                    k * Ni *
                                    ffv.shape_value_component(j, q, comp[j]) *
                                    N[comp[j]] * JxW;
                            }
                        }
                    }
                }

            cell->get_dof_indices(ind);
            system_dof_indices(ind, pind, all);
            if (with_matrix)
              constraints.distribute_local_to_global(K, r, all, matrix, rhs);
            else
              constraints.distribute_local_to_global(r, all, rhs);
            if (amg_blocks)
              {
                for (unsigned int i = 0; i < n; ++i)
                  for (unsigned int j = 0; j < n; ++j)
                    K_uu(i, j) = K(i, j);
                constraints.distribute_local_to_global(K_uu, ind, displacement_matrix);
                schur_matrix.add(pind, S);
              }
          }
      if (with_matrix)
        matrix.compress(VectorOperation::add);
      if (amg_blocks)
        {
          displacement_matrix.compress(VectorOperation::add);
          schur_matrix.compress(VectorOperation::add);
        }
      rhs.compress(VectorOperation::add);
      if (with_matrix)
        {
          assembly_seconds += timer.wall_time();
          ++n_assemblies;
        }
    }

    void
    QuasiStaticSolver::system_dof_indices(const std::vector<types::global_dof_index> &ind,
                                          const std::vector<types::global_dof_index> &pind,
                                          std::vector<types::global_dof_index>       &all) const
    {
      std::copy(ind.begin(), ind.end(), all.begin());
      for (unsigned int k = 0; k < pind.size(); ++k)
        all[ind.size() + k] = pind[k] + dof_handler.n_dofs();
    }

    void
    QuasiStaticSolver::pack_state(TrilinosWrappers::MPI::Vector &x) const
    {
      x.reinit(system_owned, comm);
      TrilinosWrappers::MPI::Vector u(owned, comm);
      u = solution;
      std::copy(u.begin(), u.end(), x.begin());
      if (mixed)
        {
          TrilinosWrappers::MPI::Vector p(pressure_owned, comm);
          p = pressure;
          // system_owned's local elements: the owned displacement DoFs, then
          // the owned pressure DoFs (ascending global indices)
          auto xp = x.begin() + owned.n_elements();
          for (auto it = p.begin(); it != p.end(); ++it, ++xp)
            *xp = *it / pressure_scale;
        }
    }

    void
    QuasiStaticSolver::unpack_state(const TrilinosWrappers::MPI::Vector &x,
                                    TrilinosWrappers::MPI::Vector &u_ghosted,
                                    TrilinosWrappers::MPI::Vector &p_ghosted) const
    {
      TrilinosWrappers::MPI::Vector u(owned, comm);
      std::copy(x.begin(), x.begin() + owned.n_elements(), u.begin());
      u_ghosted.reinit(owned, relevant, comm);
      u_ghosted = u;
      if (mixed)
        {
          TrilinosWrappers::MPI::Vector p(pressure_owned, comm);
          auto                          xp = x.begin() + owned.n_elements();
          for (auto it = p.begin(); it != p.end(); ++it, ++xp)
            *it = *xp * pressure_scale;
          p_ghosted.reinit(pressure_owned, pressure_relevant, comm);
          p_ghosted = p;
        }
    }

    double
    QuasiStaticSolver::residual_norm(const TrilinosWrappers::MPI::Vector &x_owned,
                                     const double                         load)
    {
      TrilinosWrappers::MPI::Vector u, p;
      unpack_state(x_owned, u, p);
      int failed = 0;
      try
        {
          assemble(u, p, load, false);
        }
      catch (const NonPhysicalDeformation &)
        {
          failed = 1;
        }
      // Every rank must agree on the outcome.
      if (Utilities::MPI::max(failed, comm) > 0)
        return std::numeric_limits<double>::infinity();
      return rhs.l2_norm();
    }

    unsigned int
    QuasiStaticSolver::solve_linear(TrilinosWrappers::MPI::Vector &du)
    {
      Timer timer;
      du = 0;
      unsigned int its = 0;
      if (parameters.linear_solver == "direct")
        {
          // MUMPS through Amesos: the analysis (fill-reducing ordering and
          // symbolic factorisation) once, since the sparsity pattern never
          // changes; a numeric factorisation for every Newton matrix.
          if (!direct_solver)
            {
              direct_problem = std::make_unique<Epetra_LinearProblem>();
              direct_problem->SetOperator(
                const_cast<Epetra_CrsMatrix *>(&matrix.trilinos_matrix()));
              Amesos factory;
              direct_solver.reset(factory.Create("Amesos_Mumps", *direct_problem));
              require(direct_solver != nullptr,
                      "Structure/Nonlinear solver/Linear solver = direct: this Trilinos has no MUMPS "
                      "(Amesos_Mumps); use Linear solver = amg");
              require(direct_solver->SymbolicFactorization() == 0,
                      "Structure/Nonlinear solver/Linear solver = direct: the MUMPS analysis failed");
            }
          direct_problem->SetLHS(&du.trilinos_vector());
          direct_problem->SetRHS(&rhs.trilinos_vector());
          // a singular matrix (e.g. a deformation past the limit point)
          // fails this Newton step like a linear solver that does not
          // converge, on every rank together
          int failed = direct_solver->NumericFactorization() != 0 ? 1 : 0;
          if (Utilities::MPI::max(failed, comm) == 0)
            failed = direct_solver->Solve() != 0 ? 1 : 0;
          if (Utilities::MPI::max(failed, comm) > 0)
            throw SolverControl::NoConvergence(0, 0);
          its = 1;
        }
      else
        {
          TrilinosWrappers::PreconditionAMG::AdditionalData data;
          data.elliptic              = true;
          data.higher_order_elements = parameters.degree > 1;
          data.smoother_sweeps       = 2;
          data.aggregation_threshold = 1e-4;
          data.constant_modes = constant_modes;
          Teuchos::ParameterList              list;
          std::unique_ptr<Epetra_MultiVector> translations;
          // the matrix AMG works on: the displacement block for mixed
          const TrilinosWrappers::SparseMatrix &amg_matrix =
            mixed ? displacement_matrix : matrix;
          data.set_parameters(list, translations, amg_matrix);
          list.set("null space: type", "pre-computed");
          list.set("null space: dimension", 6);
          list.set("null space: vectors", rigid_body_modes->Values());
          TrilinosWrappers::PreconditionAMG amg;
          amg.initialize(amg_matrix, list);

          SolverControl control(parameters.max_linear,
                                parameters.linear_tolerance * rhs.l2_norm());
          if (mixed)
            {
              const BlockTriangularPreconditioner prec(matrix,
                                                       amg,
                                                       schur_matrix,
                                                       system_owned,
                                                       owned,
                                                       pressure_owned,
                                                       comm);
              SolverFGMRES<TrilinosWrappers::MPI::Vector> fgmres(
                control,
                SolverFGMRES<TrilinosWrappers::MPI::Vector>::AdditionalData(200));
              fgmres.solve(matrix, du, rhs, prec);
            }
          else
            {
              SolverGMRES<TrilinosWrappers::MPI::Vector> gmres(
                control,
                SolverGMRES<TrilinosWrappers::MPI::Vector>::AdditionalData(200));
              gmres.solve(matrix, du, rhs, amg);
            }
          its = control.last_step();
        }
      constraints.distribute(du);
      solve_seconds += timer.wall_time();
      return its;
    }

    bool
    QuasiStaticSolver::newton(const double load, StepStats &stats)
    {
      const double tolerance =
        parameters.residual_tolerance * reference_residual;
      TrilinosWrappers::MPI::Vector u(system_owned, comm),
        du(system_owned, comm), trial(system_owned, comm);
      pack_state(u);
      double r = residual_norm(u, load);
      for (unsigned int it = 0; it < parameters.max_newton; ++it)
        {
          if (!std::isfinite(r))
            return false;
          if (r <= tolerance)
            {
              stats.residual = r;
              return true;
            }
          {
            TrilinosWrappers::MPI::Vector ug, pg;
            unpack_state(u, ug, pg);
            int failed = 0;
            try
              {
                assemble(ug, pg, load, true);
              }
            catch (const NonPhysicalDeformation &)
              {
                failed = 1;
              }
            if (Utilities::MPI::max(failed, comm) > 0)
              return false;
          }
          try
            {
              const unsigned int its = solve_linear(du);
              stats.linear_iterations += its;
              max_linear_newton = std::max(max_linear_newton, its);
            }
          catch (const SolverControl::NoConvergence &)
            {
              log << "    linear solver did not converge\n";
              return false;
            }
          ++stats.newton_iterations;

          // Line search on the directional derivative of the energy,
          // s(alpha) = du . R(u + alpha du) (s(0) = -du . K du < 0): accept
          // alpha once |s(alpha)| <= 0.8 |s(0)|. The residual norm is a poor
          // merit function for slender bodies: the first step of a bending
          // beam raises large self-equilibrated axial forces that the next
          // step removes.
          const double s0 = -(du * rhs);
          double       alpha = 1.0, r_trial = r;
          bool         accepted = false;
          for (unsigned int ls = 0; ls < (parameters.line_search ? 8 : 1); ++ls)
            {
              trial = u;
              trial.add(alpha, du);
              r_trial = residual_norm(trial, load);
              const double s_alpha = std::isfinite(r_trial) ?
                                       -(du * rhs) :
                                       std::numeric_limits<double>::infinity();
              if (parameters.verbose)
                log << "      ls alpha " << alpha << " s0 " << s0
                    << " s " << s_alpha << " r_trial " << r_trial << "\n";
              if (std::isfinite(r_trial) &&
                  (!parameters.line_search ||
                   std::abs(s_alpha) <= 0.8 * std::abs(s0)))
                {
                  accepted = true;
                  break;
                }
              alpha *= 0.5;
            }
          if (!accepted)
            return false;
          u = trial;
          r = r_trial;
          // Round-off floor: with a large Beta the residual cannot fall much
          // below eps * Beta * |grad u| relative to a small load, so a step
          // that moves the solution by less than the displacement tolerance
          // (relative to |u|) also ends the iteration.
          const double du_norm = alpha * du.l2_norm();
          if (alpha == 1.0 &&
              du_norm <= parameters.displacement_tolerance * u.l2_norm())
            {
              unpack_state(u, solution, pressure);
              stats.residual = r;
              return true;
            }
          if (parameters.verbose)
            log << "    newton " << it << " alpha " << alpha << " residual "
                << r / reference_residual << "\n";
          unpack_state(u, solution, pressure);
        }
      stats.residual = r;
      return r <= tolerance;
    }

    double
    QuasiStaticSolver::cavity_volume() const
    {
      if (parameters.cavity_id < 0)
        return nan;
      const QGaussSimplex<2> face_quad(parameters.quadrature_points + 1);
      FEFaceValues<3>        ffv(*mapping,
                          *fe,
                          face_quad,
                          update_values | update_gradients |
                            update_normal_vectors | update_JxW_values |
                            update_quadrature_points);
      const FEValuesExtractors::Vector disp(0);
      std::vector<Tensor<2, 3>>        g(face_quad.size());
      std::vector<Tensor<1, 3>>        v(face_quad.size());
      double                           V = 0;
      for (const auto &cell : dof_handler.active_cell_iterators())
        if (cell->is_locally_owned())
          for (const auto f : cell->face_indices())
            if (cell->face(f)->at_boundary() &&
                cell->face(f)->boundary_id() ==
                  static_cast<unsigned int>(parameters.cavity_id))
              {
                ffv.reinit(cell, f);
                ffv[disp].get_function_gradients(solution, g);
                ffv[disp].get_function_values(solution, v);
                for (unsigned int q = 0; q < face_quad.size(); ++q)
                  {
                    const Tensor<2, 3> F = unit_symmetric_tensor<3>() + g[q];
                    const Tensor<1, 3> nda =
                      determinant(F) * (transpose(invert(F)) *
                                        ffv.normal_vector(q)) *
                      ffv.JxW(q);
                    const double z = ffv.quadrature_point(q)[2] + v[q][2];
                    // The solid's outward normal points into the cavity.
                    V -= (z - parameters.cavity_base) * nda[2];
                  }
              }
      return Utilities::MPI::sum(V, comm);
    }

    std::vector<Point<3>>
    QuasiStaticSolver::probe_positions() const
    {
      std::vector<Point<3>> out;
      const unsigned int    rank = Utilities::MPI::this_mpi_process(comm);
      for (const auto &probe : parameters.probes)
        {
          // Find a locally owned cell holding the point (barycentric test on
          // the straight tet; deal.II 9.4's point location on simplices is
          // unreliable), evaluate X + u there, and take the lowest rank's.
          Point<3>     x;
          unsigned int found = numbers::invalid_unsigned_int;
          const double tol   = 1e-10;
          for (const auto &cell : dof_handler.active_cell_iterators())
            if (cell->is_locally_owned())
              {
                const Point<3> xi = affine_unit_point(cell, probe.position);
                if (!inside_unit_tet(xi, tol))
                  continue;
                const Quadrature<3> q(std::vector<Point<3>>(1, xi),
                                      std::vector<double>(1, 1.0));
                FEValues<3>         fev(*mapping,
                                *fe,
                                q,
                                update_values | update_quadrature_points);
                fev.reinit(cell);
                std::vector<Tensor<1, 3>> u(1);
                fev[FEValuesExtractors::Vector(0)].get_function_values(solution,
                                                                       u);
                x     = fev.quadrature_point(0) + u[0];
                found = rank;
                break;
              }
          const unsigned int owner = Utilities::MPI::min(found, comm);
          require(owner != numbers::invalid_unsigned_int,
                  "Structure/Measurements/Probes: probe <" + probe.name +
                    "> lies outside the mesh");
          for (unsigned int d = 0; d < 3; ++d)
            x[d] = Utilities::MPI::sum(rank == owner ? x[d] : 0.0, comm);
          out.push_back(x);
        }
      return out;
    }

    void
    QuasiStaticSolver::record_level(const double load)
    {
      LoadLevelResult res;
      res.load            = load;
      res.cavity_volume   = cavity_volume();
      res.probe_positions = probe_positions();
      results.push_back(res);
      std::vector<double> row = {load, res.cavity_volume / units::mL};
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
      for (unsigned int i = 0; i < res.probe_positions.size(); ++i)
        log << "  " << parameters.probes[i].name << " = ("
            << res.probe_positions[i][0] / units::mm << ", "
            << res.probe_positions[i][1] / units::mm << ", "
            << res.probe_positions[i][2] / units::mm << ") mm";
      log << "\n";
    }

    void
    QuasiStaticSolver::write_output(const double load, const unsigned int index)
    {
      if (!parameters.write_vtu)
        return;
      DataOut<3> data_out;
      data_out.attach_dof_handler(dof_handler);
      std::vector<DataComponentInterpretation::DataComponentInterpretation>
        interpretation(3,
                       DataComponentInterpretation::component_is_part_of_vector);
      data_out.add_data_vector(solution,
                               std::vector<std::string>(3, "displacement"),
                               DataOut<3>::type_dof_data,
                               interpretation);
      if (mixed)
        data_out.add_data_vector(pressure_dof_handler, pressure, "pressure");
      Vector<float> material(tria.n_active_cells()), rank(tria.n_active_cells());
      std::vector<Vector<float>> fibre(3, Vector<float>(tria.n_active_cells()));
      for (const auto &cell : tria.active_cell_iterators())
        if (cell->is_locally_owned())
          {
            material[cell->active_cell_index()] = cell->material_id();
            rank[cell->active_cell_index()] =
              Utilities::MPI::this_mpi_process(comm);
            Tensor<1, 3> f;
            for (const auto &fr : fibres.at(cell->active_cell_index()))
              f += fr.f;
            if (f.norm() > 0)
              f /= f.norm();
            for (unsigned int d = 0; d < 3; ++d)
              fibre[d][cell->active_cell_index()] = f[d];
          }
      data_out.add_data_vector(material, "material_id");
      data_out.add_data_vector(rank, "rank");
      data_out.add_data_vector(fibre[0], "fibre_x");
      data_out.add_data_vector(fibre[1], "fibre_y");
      data_out.add_data_vector(fibre[2], "fibre_z");
      data_out.build_patches(*mapping, parameters.degree);
      const std::string name = data_out.write_vtu_with_pvtu_record(
        parameters.output_directory + "/", "structure", index, comm, 4);
      pvd_records.emplace_back(load, name);
      if (Utilities::MPI::this_mpi_process(comm) == 0)
        {
          std::ofstream pvd(parameters.output_directory + "/structure.pvd");
          DataOutBase::write_pvd_record(pvd, pvd_records);
        }
    }

    void
    QuasiStaticSolver::run()
    {
      solution = 0;
      if (mixed)
        pressure = 0;
      record_level(0.0);
      reference_volume = results.back().cavity_volume;
      write_output(0.0, 0);

      double       lambda = 0;
      double       dl     = 1.0 / parameters.initial_load_steps;
      unsigned int level  = 0;
      for (const double target : parameters.load_levels)
        {
          while (lambda < target - 1e-14)
            {
              const double step = std::min(dl, target - lambda);
              TrilinosWrappers::MPI::Vector saved;
              pack_state(saved);
              StepStats    stats;
              Timer        step_timer;
              const bool   ok = newton(lambda + step, stats);
              total_newton += stats.newton_iterations;
              total_linear += stats.linear_iterations;
              if (ok)
                {
                  lambda += step;
                  ++n_load_steps;
                  log << "  step " << n_load_steps << ": load " << lambda
                      << ", " << stats.newton_iterations << " Newton, "
                      << stats.linear_iterations << " linear iterations, "
                      << "residual " << stats.residual / reference_residual
                      << "\n";
                  step_series.add_row({double(n_load_steps),
                                       lambda,
                                       double(stats.newton_iterations),
                                       double(stats.linear_iterations),
                                       stats.residual / reference_residual,
                                       step_timer.wall_time()});
                  if (Utilities::MPI::this_mpi_process(comm) == 0)
                    step_series.flush();
                  if (stats.newton_iterations <= 5)
                    dl = std::min(1.5 * dl, 1.0);
                }
              else
                {
                  unpack_state(saved, solution, pressure);
                  ++n_cuts;
                  dl = 0.5 * step;
                  log << "  Newton failed at load " << lambda + step
                      << "; cutting the load step to " << dl << "\n";
                  if (Utilities::MPI::this_mpi_process(comm) == 0)
                    step_series.flush();
                  require(dl >= parameters.minimum_load_step,
                          "Structure/Nonlinear solver: Newton failed at load "
                          "factor " +
                            std::to_string(lambda + step) + " (from " +
                            std::to_string(lambda) +
                            ") and the load step would fall below Minimum "
                            "load step = " +
                            std::to_string(parameters.minimum_load_step) +
                            ". The deformation is non-physical (det F <= 0) "
                            "or the solve diverges: refine the mesh, lower "
                            "the load, or lower Beta" +
                            std::string(parameters.degree == 2 && !parameters.mean_dilatation ?
                                          " (or, for P2 at a large Beta, set Structure/Volumetric "
                                          "formulation = mean dilatation)" :
                                          "") +
                            ". Results up to load " +
                            std::to_string(lambda) + " are in the output "
                            "directory.");
                }
            }
          ++level;
          record_level(target);
          write_output(target, level);
        }
      if (Utilities::MPI::this_mpi_process(comm) == 0)
        step_series.flush();
    }

    void
    QuasiStaticSolver::fill_summary(Summary &s) const
    {
      s.set("structure_cells", double(tria.n_global_active_cells()));
      s.set("structure_dofs",
            double(dof_handler.n_dofs() +
                   (mixed ? pressure_dof_handler.n_dofs() : 0)));
      if (mixed)
        s.set("structure_pressure_dofs", double(pressure_dof_handler.n_dofs()));
      s.set("element_degree", double(parameters.degree));
      s.set("load_steps", double(n_load_steps));
      s.set("load_step_cuts", double(n_cuts));
      s.set("newton_iterations", double(total_newton));
      s.set("linear_iterations", double(total_linear));
      s.set("linear_iterations_per_newton",
            total_newton > 0 ? double(total_linear) / total_newton : 0.0);
      s.set("linear_iterations_per_newton_max", double(max_linear_newton));
      s.set("assembly_seconds", assembly_seconds);
      s.set("assembly_cells_per_second",
            assembly_seconds > 0 ?
              n_assemblies * double(tria.n_global_active_cells()) /
                assembly_seconds :
              0.0);
      s.set("linear_solve_seconds", solve_seconds);
      s.set("setup_seconds", setup_seconds);
      s.set("fibre_orthonormality_error", fibres.orthonormality_error(comm));
      {
        // The relative volume change of the whole body, int (J - 1) dX /
        // int dX (0 for an incompressible material; the mixed formulation
        // makes it int (exp(p/Beta) - 1) dX / int dX exactly).
        const QGaussSimplex<3> quad(parameters.quadrature_points + 1);
        FEValues<3> fev(*mapping, *fe, quad, update_gradients | update_JxW_values);
        std::vector<Tensor<2, 3>> g(quad.size());
        double                    V = 0, dV = 0;
        for (const auto &cell : dof_handler.active_cell_iterators())
          if (cell->is_locally_owned())
            {
              fev.reinit(cell);
              fev[FEValuesExtractors::Vector(0)].get_function_gradients(solution, g);
              for (unsigned int q = 0; q < quad.size(); ++q)
                {
                  V += fev.JxW(q);
                  dV += (determinant(unit_symmetric_tensor<3>() + g[q]) - 1.0) *
                        fev.JxW(q);
                }
            }
        s.set("body_volume_change",
              Utilities::MPI::sum(dV, comm) / Utilities::MPI::sum(V, comm));
      }
      if (parameters.fibre_rule == "laplace_transmural")
        {
          s.set("transmural_phi_min", fibres.phi_min);
          s.set("transmural_phi_max", fibres.phi_max);
        }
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
        }
      if (parameters.klotz)
        {
          // Klotz et al. 2006: EDP = A_n EDV_n^B_n, EDV_n = (V-V0)/(V30-V0),
          // with V0 the unloaded model volume (the seed paper's convention).
          const double An = 27.78, Bn = 2.76;
          const auto   pit =
            parameters.pressure.find(static_cast<unsigned int>(parameters.cavity_id));
          require(pit != parameters.pressure.end(),
                  "Structure/Measurements/Klotz: the cavity boundary carries "
                  "no Pressure");
          const double pmax = pit->second / units::mmHg;
          double       V30  = nan;
          for (const auto &r : results)
            if (std::abs(r.load * pmax - 30.0) < 1e-6)
              V30 = r.cavity_volume;
          require(std::isfinite(V30),
                  "Structure/Measurements/Klotz: no load level gives 30 mmHg");
          double       e_all = 0, e_525 = 0;
          unsigned int n_all = 0, n_525 = 0;
          CsvSeries    klotz(parameters.output_directory + "/klotz.csv",
                          {"pressure_mmhg",
                           "volume_ml",
                           "edv_normalized",
                           "klotz_pressure_mmhg"});
          for (const auto &r : results)
            {
              const double p = r.load * pmax;
              const double En =
                (r.cavity_volume - reference_volume) / (V30 - reference_volume);
              const double pk = An * std::pow(std::max(En, 0.0), Bn);
              klotz.add_row({p, r.cavity_volume / units::mL, En, pk});
              if (p < 5.0 - 1e-9)
                continue;
              e_all += (p - pk) * (p - pk);
              ++n_all;
              if (p <= 25.0 + 1e-9)
                {
                  e_525 += (p - pk) * (p - pk);
                  ++n_525;
                }
              s.set("volume_at_" + std::to_string(int(std::round(p))) +
                      "_mmhg_ml",
                    r.cavity_volume / units::mL);
            }
          if (Utilities::MPI::this_mpi_process(comm) == 0)
            klotz.flush();
          s.set("klotz_rmse_mmhg", std::sqrt(e_all / std::max(1u, n_all)));
          s.set("klotz_rmse_5_25_mmhg", std::sqrt(e_525 / std::max(1u, n_525)));
        }
    }
  } // namespace structure
} // namespace ifed
