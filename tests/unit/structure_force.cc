// The force contributions of a structure part (ElasticForce, FollowerPressure,
// NormalSprings, Tether, BodyDamping) and the part's lumped mass, in 2D
// (plane strain, triangles) and 3D (tetrahedra), P1 and P2, computed by
// ForceSet::compute_force without any solve. Checked against references that
// do not use the code under test:
//  - the reference state is stress free: b = 0;
//  - b = -dE/du: a central difference of the total strain energy
//    E = sum int W(F) dX (Material::energy; for mean dilatation the
//    isochoric part plus U(theta_e) V_e) along a smooth direction;
//  - the tangent: K d = -(b(u + e d) - b(u - e d)) / (2e);
//  - an internal force has no net force and no net torque: sum_i b_i = 0 and
//    sum_i x_i x b_i = 0 at the current nodes (P F^T symmetric, and the
//    translations and rotations lie in the FE space);
//  - plane strain: under a homogeneous stretch F = diag(l1, l2) of the
//    rectangle [0, 2] x [0, 1] the nodes on x = 2 carry -P_11 H, with P of
//    the 3D law at diag(l1, l2, 1);
//  - follower pressure p on x = 2 (3D: the face x = 2 of the box): the
//    total force is -p times the deformed area times e_x;
//  - tethers and damping: a uniform gap or velocity gives kappa gap V,
//    -eta U V;
//  - the nodal-quadrature lumped mass sums to the volume per component;
//  - with a reference gradient G (Structure/Mesh/Reference gradient) the
//    same identities hold for the energy sum int W(F G) / det G dX;
//  - a contribution is set up before each evaluation (prepare() with the
//    evaluation's time and velocity): one that adds its prepared time t to
//    one entry per cell sums to n_cells t at two times.
// Tolerances: finite differences with e = 1e-6 have a truncation error of
// O(e^2 |u'''|) ~ 1e-12 and a round-off error of ~ 1e-16 |E| / e ~ 1e-10
// relative, so 1e-6 relative is a safe bound that a wrong derivative (an
// error of order 1) cannot meet; the exact identities hold to round-off,
// 1e-10 relative to the largest |b_i|.
#include <deal.II/base/function.h>

#include <deal.II/fe/fe_values.h>
#include <deal.II/grid/grid_generator.h>
#include <deal.II/numerics/vector_tools.h>

#include <ifed/structure/force.h>
#include <ifed/structure/part.h>

#include "../tests.h"
#include "structure_helpers.h"

using namespace dealii;
using namespace ifed::structure;
using ifed_tests::Homogeneous;

namespace
{
  /** A smooth displacement direction (m), the same on any rank count. */
  template <int dim>
  class Direction : public Function<dim>
  {
  public:
    Direction(const double scale, const double phase)
        : Function<dim>(dim)
        , scale(scale)
        , phase(phase)
    {
    }
    double
    value(const Point<dim> &p, const unsigned int c) const override
    {
      double s = phase + 0.7 * c;
      for (unsigned int d = 0; d < dim; ++d)
        s += (1.1 + 0.3 * d + 0.2 * c) * p[d];
      return scale * std::sin(s);
    }

  private:
    const double scale, phase;
  };

  template <int dim>
  Triangulation<dim>
  box_mesh()
  {
    Triangulation<dim> quads, simplices;
    Point<dim>         upper;
    upper[0] = 2;
    for (unsigned int d = 1; d < dim; ++d)
      upper[d] = 1;
    std::vector<unsigned int> subdivisions(dim, 2);
    subdivisions[0] = 4;
    GridGenerator::subdivided_hyper_rectangle(quads,
                                              subdivisions,
                                              Point<dim>(),
                                              upper);
    GridGenerator::convert_hypercube_to_simplex_mesh(quads, simplices);
    // boundary id 1 on x = 2, 0 elsewhere
    for (const auto &cell : simplices.active_cell_iterators())
      for (const auto f : cell->face_indices())
        if (cell->face(f)->at_boundary())
          cell->face(f)->set_boundary_id(
            std::abs(cell->face(f)->center()[0] - 2) < 1e-12 ? 1 : 0);
    return simplices;
  }

  template <int dim>
  StructureParameters
  parameters(const unsigned int degree, const std::string &law)
  {
    StructureParameters p;
    p.degree            = degree;
    p.quadrature_points = degree + 1;
    MaterialParameters m;
    if (law == "neo_hookean")
      {
        m.law  = Law::neo_hookean;
        m.a    = 2.0e3;
        m.beta = 5.0e4;
      }
    else
      {
        Material::apply_preset(law, m);
        m.beta = 5.0e4;
      }
    m.activation         = "none";
    m.prestrain_gamma_f  = -0.05; // an active fibre strain, to exercise F_A
    p.materials[0]       = m;
    p.fibre_rule         = "constant";
    p.fibre_direction    = Tensor<1, 3>({std::cos(0.3), std::sin(0.3), 0.0});
    p.sheet_direction    = Tensor<1, 3>({-std::sin(0.3), std::cos(0.3), 0.0});
    p.active_strain_time = -1;
    return p;
  }

  /** Total strain energy sum int W dX at the ghosted displacement @p u. */
  template <int dim>
  double
  energy(const Part<dim>                     &part,
         const TrilinosWrappers::MPI::Vector &u,
         const bool                           mean_dilatation)
  {
    FEValues<dim>                    fev(*part.mapping,
                      *part.fe,
                      part.quadrature(),
                      update_gradients | update_JxW_values);
    std::vector<Tensor<2, dim>>      grads(part.quadrature().size());
    const FEValuesExtractors::Vector disp(0);
    double                           E = 0;
    for (const auto &cell : part.dof_handler.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          fev.reinit(cell);
          fev[disp].get_function_gradients(u, grads);
          const Material &mat =
            part.material(cell->material_id(), mean_dilatation);
          double V = 0, v = 0;
          for (unsigned int q = 0; q < grads.size(); ++q)
            {
              Tensor<2, 3> F = unit_symmetric_tensor<3>();
              for (unsigned int a = 0; a < dim; ++a)
                for (unsigned int b = 0; b < dim; ++b)
                  F[a][b] += grads[q][a][b];
              // a reference gradient G: the energy per mesh volume W(F G) / det
              // G
              Tensor<2, 3> G  = unit_symmetric_tensor<3>();
              const auto  &Gs = part.reference_gradients(cell);
              for (unsigned int a = 0; a < dim && !Gs.empty(); ++a)
                for (unsigned int b = 0; b < dim; ++b)
                  G[a][b] = Gs[q][a][b];
              E += mat.energy(F * G,
                              part.fibre_frames(cell)[q],
                              part.active_fibre_strain(0),
                              0.0) /
                   determinant(G) * fev.JxW(q);
              V += fev.JxW(q);
              v += determinant(F) * fev.JxW(q);
            }
          if (mean_dilatation)
            E +=
              VolumetricEnergy::energy(part.material(0).get_parameters().beta,
                                       v / V) *
              V;
        }
    return Utilities::MPI::sum(E, part.comm);
  }

  template <int dim>
  void
  interpolate(const Part<dim>               &part,
              const Function<dim>           &f,
              TrilinosWrappers::MPI::Vector &ghosted)
  {
    TrilinosWrappers::MPI::Vector owned(part.owned, part.comm);
    VectorTools::interpolate(*part.mapping, part.dof_handler, f, owned);
    ghosted.reinit(part.owned, part.relevant, part.comm);
    ghosted = owned;
  }

  /** Sum of b per component and the torque sum (x_i x b_i) at x = X + u. */
  template <int dim>
  void
  resultants(const Part<dim>                     &part,
             const TrilinosWrappers::MPI::Vector &u,
             const TrilinosWrappers::MPI::Vector &b,
             Tensor<1, 3>                        &force,
             Tensor<1, 3>                        &torque)
  {
    force  = 0;
    torque = 0;
    TrilinosWrappers::MPI::Vector bg(part.owned, part.relevant, part.comm);
    bg = b;
    // x_i of every owned node: gather per cell (each DoF counted once: owned)
    std::vector<types::global_dof_index> ind(part.fe->n_dofs_per_cell());
    std::set<types::global_dof_index>    done;
    const unsigned int                   n_nodes = ind.size() / dim;
    for (const auto &cell : part.dof_handler.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          cell->get_dof_indices(ind);
          for (unsigned int node = 0; node < n_nodes; ++node)
            {
              // the dim DoFs of a node (FESystem of dim copies: a node's
              // components are dim consecutive local indices)
              const unsigned int i0 =
                part.fe->component_to_system_index(0, node);
              if (!part.owned.is_element(ind[i0]) ||
                  !done.insert(ind[i0]).second)
                continue;
              Tensor<1, 3> x, f;
              for (unsigned int c = 0; c < dim; ++c)
                {
                  const auto g =
                    ind[part.fe->component_to_system_index(c, node)];
                  x[c] = part.reference_position[g] + u[g];
                  f[c] = bg[g];
                }
              force += f;
              torque += cross_product_3d(x, f);
            }
        }
    for (unsigned int c = 0; c < 3; ++c)
      {
        force[c]  = Utilities::MPI::sum(force[c], part.comm);
        torque[c] = Utilities::MPI::sum(torque[c], part.comm);
      }
  }

  void
  report(const std::string &what, const double error, const double tolerance)
  {
    if (Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0)
      deallog << what << ": " << ifed_tests::yes(error <= tolerance)
              << std::endl;
    if (!(error <= tolerance) &&
        Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0)
      std::cout << what << ": error " << error << " > " << tolerance << "\n";
  }

  template <int dim>
  void
  check(const unsigned int degree,
        const std::string &law,
        const bool         mean_dilatation,
        const std::string &reference_gradient = "")
  {
    const MPI_Comm      comm = MPI_COMM_WORLD;
    StructureParameters prm  = parameters<dim>(degree, law);
    prm.reference_gradient   = reference_gradient;
    prm.length_unit =
      1.0; // the box is in metres, and so are the expressions of G
    Part<dim> part(prm, comm);
    part.setup(box_mesh<dim>());
    const std::string name =
      std::to_string(dim) + "D P" + std::to_string(degree) + " " + law +
      (mean_dilatation ? " mean dilatation" : " pointwise") +
      (reference_gradient.empty() ? "" : " with a reference gradient");
    ForceSet<dim> elastic;
    elastic.add(
      std::make_unique<ElasticForce<dim>>(part, 0.0, mean_dilatation, false));

    TrilinosWrappers::MPI::Vector u, d, zero, b(part.owned, comm),
      bp(part.owned, comm), bm(part.owned, comm);
    interpolate(part, Functions::ZeroFunction<dim>(dim), zero);
    // the reference state carries the fibre prestrain: b = 0 only without it
    // (and without a reference gradient, which pre-stresses the mesh)
    if (reference_gradient.empty())
      {
        StructureParameters free            = prm;
        free.materials[0].prestrain_gamma_f = 0;
        Part<dim> relaxed(free, comm);
        relaxed.setup(box_mesh<dim>());
        ForceSet<dim> f;
        f.add(std::make_unique<ElasticForce<dim>>(
          relaxed, 0.0, mean_dilatation, false));
        TrilinosWrappers::MPI::Vector z, b0(relaxed.owned, comm);
        interpolate(relaxed, Functions::ZeroFunction<dim>(dim), z);
        f.compute_force(relaxed, z, z, 0, 1, b0);
        report(name + ": stress free at the reference", b0.linfty_norm(), 1e-9);
      }

    interpolate(part, Direction<dim>(0.08, 0.2), u);
    interpolate(part, Direction<dim>(1.0, 1.3), d);
    elastic.compute_force(part, u, zero, 0, 1, b);
    const double bmax = b.linfty_norm();

    // b = -dE/du along d
    const double                  eps = 1e-6;
    TrilinosWrappers::MPI::Vector up(part.owned, comm), um(part.owned, comm),
      ug(part.owned, part.relevant, comm), dg(part.owned, comm);
    dg = d;
    up = u;
    up.add(eps, dg);
    um = u;
    um.add(-eps, dg);
    ug                               = up;
    const double                  Ep = energy(part, ug, mean_dilatation);
    TrilinosWrappers::MPI::Vector upg(ug);
    elastic.compute_force(part, upg, zero, 0, 1, bp);
    ug                               = um;
    const double                  Em = energy(part, ug, mean_dilatation);
    TrilinosWrappers::MPI::Vector umg(ug);
    elastic.compute_force(part, umg, zero, 0, 1, bm);
    const double dE = (Ep - Em) / (2 * eps);
    const double bd = b * dg;
    report(name + ": b = -dE/du", std::abs(dE + bd) / std::abs(bd), 1e-6);

    // the tangent against the difference of b
    {
      const unsigned int                   n = part.fe->n_dofs_per_cell();
      FullMatrix<double>                   K(n, n);
      Vector<double>                       local(n), dl(n), Kd(n);
      CellState<dim>                       state;
      std::vector<types::global_dof_index> ind(n);
      TrilinosWrappers::MPI::Vector        Kdg(part.owned, comm);
      state.displacement.reinit(n);
      state.velocity.reinit(n);
      for (const auto &cell : part.dof_handler.active_cell_iterators())
        if (cell->is_locally_owned())
          {
            state.cell = cell;
            cell->get_dof_values(u, state.displacement);
            cell->get_dof_values(d, dl);
            K     = 0;
            local = 0;
            elastic.add_cell(state, local, &K);
            K.vmult(Kd, dl);
            cell->get_dof_indices(ind);
            Kdg.add(ind, Kd);
          }
      Kdg.compress(VectorOperation::add);
      TrilinosWrappers::MPI::Vector fd(part.owned, comm);
      fd = bp;
      fd.add(-1.0, bm);
      fd *= -1.0 / (2 * eps);
      fd.add(-1.0, Kdg);
      report(name + ": tangent K = -db/du",
             fd.linfty_norm() / Kdg.linfty_norm(),
             1e-6);
    }

    // no net force or torque
    Tensor<1, 3> force, torque;
    resultants(part, u, b, force, torque);
    report(name + ": net force 0", force.norm() / bmax, 1e-10);
    report(name + ": net torque 0", torque.norm() / bmax, 1e-10);

    // lumped mass: the volume per component
    report(name + ": lumped mass sums to the volume",
           std::abs(part.lumped_mass.l1_norm() / dim - 2.0) / 2.0,
           1e-12);
    report(name + ": lumped mass positive",
           part.lumped_mass.min() > 0 ? 0.0 : 1.0,
           0.0);
  }

  /** Plane strain, follower pressure, tethers and damping under a homogeneous
   * state. */
  template <int dim>
  void
  check_homogeneous(const unsigned int degree)
  {
    const MPI_Comm            comm = MPI_COMM_WORLD;
    const StructureParameters prm  = parameters<dim>(degree, "neo_hookean");
    Part<dim>                 part(prm, comm);
    part.setup(box_mesh<dim>());
    const std::string name =
      std::to_string(dim) + "D P" + std::to_string(degree) + " homogeneous";
    Tensor<2, dim> F;
    F[0][0] = 1.2;
    F[1][1] = 0.9;
    if (dim == 3)
      F[dim - 1][dim - 1] = 1.05;
    TrilinosWrappers::MPI::Vector u, zero, b(part.owned, comm);
    interpolate(part, Homogeneous<dim>(F), u);
    interpolate(part, Functions::ZeroFunction<dim>(dim), zero);
    const double area =
      1.0; // of the face x = 2 (height 1; depth 1 in 3D, per unit depth in 2D)
    const double volume = 2.0;

    // elastic: nodes on x = 2 carry -P_11 times the reference face area
    {
      ForceSet<dim> elastic;
      elastic.add(std::make_unique<ElasticForce<dim>>(part, 0.0, false, false));
      elastic.compute_force(part, u, zero, 0, 1, b);
      Tensor<2, 3> F3 = unit_symmetric_tensor<3>();
      for (unsigned int a = 0; a < dim; ++a)
        F3[a][a] = F[a][a];
      // the frame is constant: any locally owned cell's
      auto cell = part.dof_handler.begin_active();
      while (!cell->is_locally_owned())
        ++cell;
      const Tensor<2, 3> P = part.material(0).stress(
        F3, part.fibre_frames(cell)[0], part.active_fibre_strain(0), 0.0);
      double                sum = 0;
      const Quadrature<dim> support(part.fe->get_unit_support_points());
      FEValues<dim>         fev(*part.mapping,
                        *part.fe,
                        support,
                        update_quadrature_points);
      std::vector<types::global_dof_index> ind(part.fe->n_dofs_per_cell());
      std::set<types::global_dof_index>    seen;
      for (const auto &cell : part.dof_handler.active_cell_iterators())
        if (cell->is_locally_owned())
          {
            fev.reinit(cell);
            cell->get_dof_indices(ind);
            for (unsigned int i = 0; i < ind.size(); ++i)
              if (part.component[i] == 0 &&
                  std::abs(fev.quadrature_point(i)[0] - 2) < 1e-12 &&
                  part.owned.is_element(ind[i]) && seen.insert(ind[i]).second)
                sum += b[ind[i]];
          }
      sum = Utilities::MPI::sum(sum, comm);
      report(name + (dim == 2 ? ": plane-strain edge force = -P_11 H"
                              : ": face force = -P_11 A"),
             std::abs(sum + P[0][0] * area) / std::abs(P[0][0]),
             1e-10);
    }
    // follower pressure on x = 2: -p times the deformed area along e_x
    {
      ForceSet<dim> pressure;
      const double  p = 3.0;
      pressure.add(std::make_unique<FollowerPressure<dim>>(
        part, std::map<unsigned int, double>{{1, p}}));
      pressure.compute_force(part, u, zero, 0, 1, b);
      Tensor<1, 3> force, torque;
      resultants(part, u, b, force, torque);
      const double deformed_area = dim == 2 ? F[1][1] : F[1][1] * F[2][2];
      Tensor<1, 3> exact;
      exact[0] = -p * deformed_area * area;
      report(name + ": follower pressure total force",
             (force - exact).norm() / std::abs(exact[0]),
             1e-10);
    }
    // tethers (offset from the reference) and damping under a uniform velocity
    {
      Tensor<1, dim> offset, U;
      offset[0] = 0.01;
      offset[1] = -0.02;
      U[0]      = 0.5;
      U[1]      = 0.25;
      TrilinosWrappers::MPI::Vector v, shift;
      interpolate(part,
                  Functions::ConstantFunction<dim>(
                    std::vector<double>(U.begin_raw(), U.end_raw())),
                  v);
      std::vector<double> s(dim, 0.0);
      s[0] = 0.004;
      interpolate(part, Functions::ConstantFunction<dim>(s), shift);
      ForceSet<dim> held;
      const double  kappa = 7.0, eta = 0.3;
      held.add(std::make_unique<Tether<dim>>(
        part, std::map<unsigned int, double>{{0, kappa}}, offset));
      held.add(std::make_unique<BodyDamping<dim>>(
        part, std::map<unsigned int, double>{{0, eta}}));
      held.compute_force(part, shift, v, 0, 1, b);
      Tensor<1, 3> force, torque, exact;
      resultants(part, shift, b, force, torque);
      for (unsigned int c = 0; c < dim; ++c)
        exact[c] = (kappa * (offset[c] - s[c]) - eta * U[c]) * volume;
      report(name + ": tether and damping total force",
             (force - exact).norm() / exact.norm(),
             1e-10);
    }
  }

  template <int dim>
  void
  check_nodal_quadrature(const unsigned int degree)
  {
    const Quadrature<dim> q   = Part<dim>::nodal_quadrature(degree);
    double                err = 0;
    // exact for 1 and every x_d on the unit simplex: int x_d = measure/(dim+1)
    const double measure = dim == 2 ? 0.5 : 1.0 / 6.0;
    double       s0      = 0;
    for (unsigned int i = 0; i < q.size(); ++i)
      s0 += q.weight(i);
    err = std::abs(s0 - measure);
    for (unsigned int d = 0; d < dim; ++d)
      {
        double s = 0;
        for (unsigned int i = 0; i < q.size(); ++i)
          s += q.weight(i) * q.point(i)[d];
        err = std::max(err, std::abs(s - measure / (dim + 1)));
      }
    report(std::to_string(dim) + "D P" + std::to_string(degree) +
             " nodal quadrature exact for linears",
           err,
           1e-15);
  }
  /** A force set up per evaluation: prepare() keeps the time, add_cell()
   * adds it to the cell's first DoF. */
  template <int dim>
  class TimedPull : public ForceContribution<dim>
  {
  public:
    void
    prepare(const Part<dim> &,
            const TrilinosWrappers::MPI::Vector &,
            const TrilinosWrappers::MPI::Vector *v,
            const double                         t) override
    {
      time         = t;
      saw_velocity = v != nullptr;
      ++calls;
    }
    void
    add_cell(const CellState<dim> &,
             Vector<double> &b,
             FullMatrix<double> *) override
    {
      b[0] += time;
    }
    double       time         = -1;
    bool         saw_velocity = false;
    unsigned int calls        = 0;
  };

  template <int dim>
  void
  check_prepare()
  {
    const MPI_Comm      comm = MPI_COMM_WORLD;
    StructureParameters prm  = parameters<dim>(1, "neo_hookean");
    prm.length_unit          = 1.0;
    Part<dim>                part(prm, comm);
    const Triangulation<dim> mesh = box_mesh<dim>();
    const double             n    = mesh.n_active_cells();
    part.setup(mesh);
    ForceSet<dim> forces;
    auto          pull = std::make_unique<TimedPull<dim>>();
    const auto   *seen = pull.get();
    forces.add(std::move(pull));
    TrilinosWrappers::MPI::Vector u(part.owned, part.relevant, comm),
      v(part.owned, part.relevant, comm), b(part.owned, comm);
    double error = 0;
    for (const double t : {0.25, 0.5})
      {
        forces.compute_force(part, u, v, t, 1.0, b);
        error = std::max(error, std::abs(b.l1_norm() - n * t) / (n * t));
      }
    const bool called = seen->calls == 2 && seen->saw_velocity;
    report(std::to_string(dim) + "D a force prepared per evaluation sums to "
                                 "n_cells t at two times",
           called ? error : 1.0,
           1e-12);
  }
} // namespace

int
main(int argc, char **argv)
{
  Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  if (Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0)
    ifed_tests::initlog();
  for (const unsigned int degree : {1u, 2u})
    {
      check_nodal_quadrature<2>(degree);
      check_nodal_quadrature<3>(degree);
      check<2>(degree, "neo_hookean", false);
      check<2>(degree, "neo_hookean", true);
      check<3>(degree, "neo_hookean", false);
      check<3>(degree, "neo_hookean", true);
      check<2>(degree, "atria", false);
      check<3>(degree, "atria", false);
      // a smooth, non-symmetric reference gradient (det G in [0.99, 1.24] in
      // 2D, [0.90, 1.08] in 3D)
      check<2>(degree,
               "atria",
               false,
               "1.1 + 0.1*y; 0.2*x; -0.1; 0.9 + 0.05*x");
      check<3>(
        degree,
        "atria",
        false,
        "1.1 + 0.1*y; 0.2*x; 0; -0.1; 0.9 + 0.05*x; 0.1*z; 0; 0.1; 1 - 0.1*x");
      check_homogeneous<2>(degree);
      check_homogeneous<3>(degree);
    }
  check_prepare<2>();
  check_prepare<3>();
}
