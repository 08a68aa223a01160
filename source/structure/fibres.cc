// ifed-heart: fibre rules.
#include <deal.II/base/quadrature_lib.h>

#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/solver_cg.h>
#include <deal.II/lac/trilinos_precondition.h>
#include <deal.II/lac/trilinos_sparse_matrix.h>
#include <deal.II/lac/trilinos_sparsity_pattern.h>
#include <deal.II/lac/trilinos_vector.h>

#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_simplex_p.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/numerics/vector_tools.h>

#include <ifed/base/collective_error.h>
#include <ifed/base/exceptions.h>
#include <ifed/base/strings.h>
#include <ifed/base/summary.h>
#include <ifed/base/units.h>
#include <ifed/structure/fibres.h>
#include <ifed/structure/land_ellipsoid.h>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

namespace ifed
{
  namespace structure
  {
    namespace
    {
      constexpr double pi = 3.14159265358979323846;

      Tensor<1, 3>
      unit(const Tensor<1, 3> &v)
      {
        const double n = v.norm();
        return n > 0 ? v / n : v;
      }

      FibreFrame
      complete_frame(const Tensor<1, 3> &f, const Tensor<1, 3> &s_guess)
      {
        FibreFrame fr;
        fr.f = unit(f);
        fr.s = unit(s_guess - (s_guess * fr.f) * fr.f);
        fr.n = cross_product_3d(fr.f, fr.s);
        return fr;
      }

      /** phi: 0 on the endocardium, 1 on the epicardium, harmonic. */
      void
      solve_transmural_laplace(const StructureParameters     &p,
                               const DoFHandler<3>           &dof_any,
                               const Mapping<3>              &mapping,
                               const MPI_Comm                 comm,
                               DoFHandler<3>                 &dof,
                               TrilinosWrappers::MPI::Vector &phi_ghosted)
      {
        const FE_SimplexP<3> fe(1);
        dof.reinit(dof_any.get_triangulation());
        dof.distribute_dofs(fe);
        const IndexSet owned = dof.locally_owned_dofs();
        IndexSet       relevant;
        DoFTools::extract_locally_relevant_dofs(dof, relevant);

        AffineConstraints<double> constraints(relevant);
        VectorTools::interpolate_boundary_values(mapping,
                                                 dof,
                                                 p.endo_id,
                                                 Functions::ConstantFunction<3>(
                                                   0.0),
                                                 constraints);
        VectorTools::interpolate_boundary_values(mapping,
                                                 dof,
                                                 p.epi_id,
                                                 Functions::ConstantFunction<3>(
                                                   1.0),
                                                 constraints);
        constraints.close();

        TrilinosWrappers::SparsityPattern sp(owned, owned, relevant, comm);
        DoFTools::make_sparsity_pattern(
          dof, sp, constraints, false, Utilities::MPI::this_mpi_process(comm));
        sp.compress();
        TrilinosWrappers::SparseMatrix A;
        A.reinit(sp);
        TrilinosWrappers::MPI::Vector rhs(owned, comm), x(owned, comm);

        const QGaussSimplex<3> quad(2);
        FEValues<3>            fev(mapping,
                        fe,
                        quad,
                        update_gradients | update_JxW_values);
        FullMatrix<double>     cm(fe.n_dofs_per_cell(), fe.n_dofs_per_cell());
        Vector<double>         cr(fe.n_dofs_per_cell());
        std::vector<types::global_dof_index> ind(fe.n_dofs_per_cell());
        for (const auto &cell : dof.active_cell_iterators())
          if (cell->is_locally_owned())
            {
              fev.reinit(cell);
              cm = 0;
              cr = 0;
              for (unsigned int q = 0; q < quad.size(); ++q)
                for (unsigned int i = 0; i < fe.n_dofs_per_cell(); ++i)
                  for (unsigned int j = 0; j < fe.n_dofs_per_cell(); ++j)
                    cm(i, j) +=
                      fev.shape_grad(i, q) * fev.shape_grad(j, q) * fev.JxW(q);
              cell->get_dof_indices(ind);
              constraints.distribute_local_to_global(cm, cr, ind, A, rhs);
            }
        A.compress(VectorOperation::add);
        rhs.compress(VectorOperation::add);

        TrilinosWrappers::PreconditionAMG amg;
        amg.initialize(A);
        SolverControl control(1000, 1e-12 * rhs.l2_norm());
        SolverCG<TrilinosWrappers::MPI::Vector> cg(control);
        cg.solve(A, x, rhs, amg);
        constraints.distribute(x);
        phi_ghosted.reinit(owned, relevant, comm);
        phi_ghosted = x;
      }

      double
      largest_cell_diameter(const Triangulation<3> &tria, const MPI_Comm comm)
      {
        double size = 0;
        for (const auto &cell : tria.active_cell_iterators())
          if (cell->is_locally_owned())
            size = std::max(size, cell->diameter());
        return Utilities::MPI::max(size, comm);
      }

      /** Whether @p text is comma-separated numbers (into @p v). */
      bool
      parse_numbers(const std::string &text, std::vector<double> &v)
      {
        bool              numbers = true;
        std::stringstream ss(text);
        for (std::string item; std::getline(ss, item, ',');)
          {
            try
              {
                std::size_t used = 0;
                v.push_back(std::stod(trim(item), &used));
                numbers = numbers && used == trim(item).size();
              }
            catch (...)
              {
                numbers = false;
              }
          }
        return numbers;
      }

      /** Rule = file: the frames of the rows of the Input file by the key of
       * their cell centre. */
      template <typename Key>
      void
      read_frames_file(
        const StructureParameters                      &p,
        const Triangulation<3>                         &tria,
        const Key                                      &key,
        std::map<std::array<long long, 3>, FibreFrame> &from_file)
      {
        std::ifstream     in(p.fibre_input_file);
        std::string       line;
        unsigned int      line_number = 0, rows = 0;
        const std::string where =
          "Structure/Fibres/Input file <" + p.fibre_input_file + ">";
        while (std::getline(in, line))
          {
            ++line_number;
            const std::string text = trim(line);
            if (text.empty())
              continue;
            std::vector<double> v;
            const bool          numbers = parse_numbers(text, v);
            if (line_number == 1 && !numbers)
              continue; // the header line
            require(numbers && v.size() == 12,
                    where + ": line " + std::to_string(line_number) +
                      " is not 12 numbers (x,y,z,f,s,n)");
            bool finite = true;
            for (const double x : v)
              finite = finite && std::isfinite(x);
            require(finite,
                    where + ": line " + std::to_string(line_number) +
                      " holds a value that is not finite");
            const Tensor<1, 3> f({v[3], v[4], v[5]}), sh({v[6], v[7], v[8]});
            require(f.norm() > 0 &&
                      (sh - (sh * f) / (f * f) * f).norm() >
                        1e-12 * sh.norm() &&
                      sh.norm() > 0,
                    where + ": line " + std::to_string(line_number) +
                      ": the fibre direction is zero or the sheet direction "
                      "is parallel to it");
            const Point<3> x(v[0], v[1], v[2]);
            require(
              from_file.emplace(key(x, 0, 0, 0), complete_frame(f, sh)).second,
              where + ": line " + std::to_string(line_number) +
                " repeats the cell centre of an earlier line");
            ++rows;
          }
        require(rows == tria.n_global_active_cells(),
                where + " has " + std::to_string(rows) +
                  " frames but the mesh has " +
                  std::to_string(tria.n_global_active_cells()) +
                  " cells: was it written for this mesh and refinement?");
      }

      template <typename Key>
      const FibreFrame *
      find_file_frame(
        const std::map<std::array<long long, 3>, FibreFrame> &from_file,
        const Key                                            &key,
        const Point<3>                                       &c)
      {
        const FibreFrame *found = nullptr;
        for (int dz = -1; dz <= 1 && !found; ++dz)
          for (int dy = -1; dy <= 1 && !found; ++dy)
            for (int dx = -1; dx <= 1 && !found; ++dx)
              {
                const auto it = from_file.find(key(c, dx, dy, dz));
                if (it != from_file.end())
                  found = &it->second;
              }
        return found;
      }

      std::string
      missing_frame_message(const StructureParameters &p, const Point<3> &c)
      {
        std::ostringstream msg;
        msg << "Structure/Fibres/Input file: <" << p.fibre_input_file
            << "> has no frame for the cell centred at (" << c[0] << ", "
            << c[1] << ", " << c[2]
            << ") m; was it written for this mesh and "
               "refinement?";
        return msg.str();
      }

      FibreFrame
      transmural_frame(const StructureParameters &p,
                       const Tensor<1, 3>        &grad_phi,
                       const double               phi)
      {
        const Tensor<1, 3> et = unit(grad_phi);
        require(grad_phi.norm() > 0,
                "Structure/Fibres: the transmural Laplace field "
                "has a zero gradient; are the endo- and "
                "epicardium boundary ids right?");
        const Tensor<1, 3> el = unit(p.long_axis - (p.long_axis * et) * et);
        const Tensor<1, 3> ec = cross_product_3d(el, et);
        const double       alpha =
          (p.helix_endo + (p.helix_epi - p.helix_endo) * phi) * pi / 180.0;
        return complete_frame(std::cos(alpha) * ec + std::sin(alpha) * el, et);
      }

      /** The angle (degrees) between the fibre of @p fr and that of Land's
       * analytic rule at @p x. */
      double
      angle_to_land_rule(const StructureParameters &p,
                         const FibreFrame          &fr,
                         const Point<3>            &x)
      {
        const FibreFrame land =
          land_ellipsoid_frame(x, p.helix_endo, p.helix_epi);
        return std::acos(std::min(1.0, std::abs(fr.f * land.f))) * 180.0 / pi;
      }
    } // namespace

    FibreFrame
    land_ellipsoid_frame(const Point<3> &x_m,
                         const double    helix_endo,
                         const double    helix_epi)
    {
      const Point<3> x(x_m / units::mm);
      const double   rho = std::sqrt(x[0] * x[0] + x[1] * x[1]);
      const double   z   = x[2];
      auto           g   = [&](const double t) {
        const double rs = land_ellipsoid::short_axis_mm(t),
                     rl = land_ellipsoid::long_axis_mm(t);
        return rho * rho / (rs * rs) + z * z / (rl * rl) - 1.0;
      };
      // g decreases in t; bisection on an interval a little wider than [0,1]
      // so that points of a polyhedral mesh just outside the wall still get
      // a coordinate, then clamp.
      double lo = -0.5, hi = 1.5;
      for (unsigned int it = 0; it < 100; ++it)
        {
          const double mid       = 0.5 * (lo + hi);
          (g(mid) > 0 ? lo : hi) = mid;
        }
      const double t  = std::min(1.0, std::max(0.0, 0.5 * (lo + hi)));
      const double rs = land_ellipsoid::short_axis_mm(t),
                   rl = land_ellipsoid::long_axis_mm(t);
      const double cu = std::max(-1.0, std::min(1.0, z / rl));
      const double u  = -std::acos(cu); // u in [-pi, 0]
      const double su = std::sin(u);
      const double v  = std::atan2(-x[1], -x[0]); // sin u <= 0
      Tensor<1, 3> eu, ev, normal;
      eu[0] = rs * cu * std::cos(v);
      eu[1] = rs * cu * std::sin(v);
      eu[2] = -rl * su;
      ev[0] = -std::sin(v) * (su < 0 ? -1.0 : 1.0);
      ev[1] = std::cos(v) * (su < 0 ? -1.0 : 1.0);
      ev[2] = 0;
      eu    = unit(eu);
      normal =
        unit(Tensor<1, 3>({x[0] / (rs * rs), x[1] / (rs * rs), z / (rl * rl)}));
      const double alpha =
        (helix_endo + (helix_epi - helix_endo) * t) * pi / 180.0;
      return complete_frame(std::sin(alpha) * eu + std::cos(alpha) * ev,
                            normal);
    }

    void
    FibreField::compute(const StructureParameters &p,
                        const DoFHandler<3>       &dof_handler,
                        const Mapping<3>          &mapping,
                        const Quadrature<3>       &quadrature,
                        const MPI_Comm             comm)
    {
      const auto &tria = dof_handler.get_triangulation();
      frames.assign(tria.n_active_cells(), {});

      DoFHandler<3>                 phi_dof;
      TrilinosWrappers::MPI::Vector phi;
      if (p.fibre_rule == "laplace_transmural")
        solve_transmural_laplace(p, dof_handler, mapping, comm, phi_dof, phi);

      // Rule = file: per-cell frames keyed by the cell centre, quantised on a
      // grid of 1e-6 of the mesh size (neighbouring keys are tried too)
      std::map<std::array<long long, 3>, FibreFrame> from_file;
      std::string                                    missing;
      double                                         key_h = 1;
      auto                                           key =
        [&](const Point<3> &x, const int dx, const int dy, const int dz) {
          return std::array<long long, 3>{
            {(long long)std::floor(x[0] / key_h) + dx,
             (long long)std::floor(x[1] / key_h) + dy,
             (long long)std::floor(x[2] / key_h) + dz}};
        };
      if (p.fibre_rule == "file")
        {
          key_h = 1e-6 * largest_cell_diameter(tria, comm);
          read_frames_file(p, tria, key, from_file);
        }

      const FE_SimplexP<3>      fe1(1);
      FEValues<3>               fev(mapping,
                      fe1,
                      quadrature,
                      update_quadrature_points | update_values |
                        update_gradients);
      std::vector<double>       phi_q(quadrature.size());
      std::vector<Tensor<1, 3>> grad_q(quadrature.size());
      double                    lo = 1e300, hi = -1e300;
      // On Land's ellipsoid, the angle of each Laplace fibre to the analytic
      // rule's (an independent construction of the same helix)
      const bool compare_land =
        p.fibre_rule == "laplace_transmural" && p.mesh_source == "lv_ellipsoid";
      double land_angle_sum = 0, land_points = 0;

      for (const auto &cell : dof_handler.active_cell_iterators())
        if (cell->is_locally_owned())
          {
            auto &fr = frames[cell->active_cell_index()];
            fr.resize(quadrature.size());
            if (p.fibre_rule == "laplace_transmural")
              {
                const typename DoFHandler<3>::active_cell_iterator pc(
                  &tria, cell->level(), cell->index(), &phi_dof);
                fev.reinit(pc);
                fev.get_function_values(phi, phi_q);
                fev.get_function_gradients(phi, grad_q);
              }
            else
              fev.reinit(typename Triangulation<3>::cell_iterator(cell));

            if (p.fibre_rule == "file")
              {
                const Point<3>    c     = cell->center();
                const FibreFrame *found = find_file_frame(from_file, key, c);
                if (!found)
                  {
                    if (missing.empty())
                      missing = missing_frame_message(p, c);
                    continue;
                  }
                for (unsigned int q = 0; q < quadrature.size(); ++q)
                  fr[q] = *found;
                continue;
              }
            for (unsigned int q = 0; q < quadrature.size(); ++q)
              {
                if (p.fibre_rule == "constant")
                  fr[q] = complete_frame(p.fibre_direction, p.sheet_direction);
                else if (p.fibre_rule == "land_ellipsoid")
                  fr[q] = land_ellipsoid_frame(fev.quadrature_point(q),
                                               p.helix_endo,
                                               p.helix_epi);
                else
                  {
                    fr[q] = transmural_frame(p, grad_q[q], phi_q[q]);
                    lo    = std::min(lo, phi_q[q]);
                    hi    = std::max(hi, phi_q[q]);
                    if (compare_land)
                      {
                        land_angle_sum +=
                          angle_to_land_rule(p, fr[q], fev.quadrature_point(q));
                        land_points += 1;
                      }
                  }
              }
          }
      // every rank stops together when a cell had no frame in the file
      if (p.fibre_rule == "file")
        throw_on_every_rank<InputError>(missing, comm);
      if (p.fibre_rule == "laplace_transmural")
        {
          phi_min = Utilities::MPI::min(lo, comm);
          phi_max = Utilities::MPI::max(hi, comm);
          if (compare_land)
            land_rule_angle_mean = Utilities::MPI::sum(land_angle_sum, comm) /
                                   Utilities::MPI::sum(land_points, comm);
        }
    }

    double
    FibreField::orthonormality_error(const MPI_Comm comm) const
    {
      double e = 0;
      for (const auto &cell_frames : frames)
        for (const auto &fr : cell_frames)
          {
            e = std::max({e,
                          std::abs(fr.f.norm() - 1),
                          std::abs(fr.s.norm() - 1),
                          std::abs(fr.n.norm() - 1),
                          std::abs(fr.f * fr.s),
                          std::abs(fr.f * fr.n),
                          std::abs(fr.s * fr.n)});
            e = std::max(e,
                         std::abs(determinant(Tensor<2, 3>(
                                    {{fr.f[0], fr.f[1], fr.f[2]},
                                     {fr.s[0], fr.s[1], fr.s[2]},
                                     {fr.n[0], fr.n[1], fr.n[2]}})) -
                                  1.0));
          }
      return Utilities::MPI::max(e, comm);
    }

    void
    FibreField::write_csv(const std::string   &path,
                          const DoFHandler<3> &dof_handler,
                          const MPI_Comm       comm) const
    {
      std::ostringstream s;
      s.precision(17); // round trip: the file is read back by Rule = file
      for (const auto &cell : dof_handler.active_cell_iterators())
        if (cell->is_locally_owned())
          {
            FibreFrame avg{};
            for (const auto &fr : frames[cell->active_cell_index()])
              {
                avg.f += fr.f;
                avg.s += fr.s;
                avg.n += fr.n;
              }
            const Point<3> c = cell->center();
            s << c[0] << ',' << c[1] << ',' << c[2];
            for (const auto &v : {avg.f, avg.s, avg.n})
              {
                const Tensor<1, 3> w = unit(v);
                s << ',' << w[0] << ',' << w[1] << ',' << w[2];
              }
            s << '\n';
          }
      const auto all = Utilities::MPI::gather(comm, s.str(), 0);
      if (Utilities::MPI::this_mpi_process(comm) == 0)
        {
          std::string text = "x_m,y_m,z_m,fx,fy,fz,sx,sy,sz,nx,ny,nz\n";
          for (const auto &t : all)
            text += t;
          write_file_atomically(path, text);
        }
    }
  } // namespace structure
} // namespace ifed
