// ifed-heart: the forces on a structure part, one object per contribution.
#ifndef ifed_structure_force_h
#define ifed_structure_force_h

#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/trilinos_vector.h>
#include <deal.II/lac/vector.h>

#include <deal.II/fe/fe_values.h>

#include <ifed/base/collective_error.h>
#include <ifed/structure/part.h>
#include <ifed/structure/volumetric_energy.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

class Epetra_Vector;

namespace ifed
{
  namespace structure
  {
    /**
     * Run @p body on this rank; if it throws NonPhysicalDeformation on any
     * rank, throw it on every rank with the message of the lowest failing
     * rank, so that the collective calls after it are reached by all ranks
     * or by none. Collective.
     */
    template <class Body>
    void
    on_every_rank(const MPI_Comm comm, const Body &body)
    {
      std::string failure;
      try
        {
          body();
        }
      catch (const NonPhysicalDeformation &e)
        {
          failure = e.what();
        }
      throw_on_every_rank<NonPhysicalDeformation>(failure, comm);
    }

    /** What a force contribution sees on one locally owned cell. */
    template <int dim>
    struct CellState
    {
      typename DoFHandler<dim>::active_cell_iterator cell;
      /** Displacement u = x - X and velocity U at the cell's DoFs (m, m/s). */
      Vector<double> displacement, velocity;
      double         time = 0;
      /** Load factor of the quasi-static driver (1 in a time loop). */
      double load = 1;
    };

    /**
     * One contribution b to the nodal load vector of a part: b_i is the
     * virtual work of the force on shape function i (N; N/m in 2D), so that
     * sum_i b_i phi_i is the force the structure exerts on the fluid in
     * the nodal coupling. A contribution adds its terms cell by cell and, on
     * request, the tangent K = -db/du (the quasi-static Newton driver).
     */
    template <int dim>
    class ForceContribution
    {
    public:
      virtual ~ForceContribution() = default;

      /**
       * Set the contribution up for one evaluation, before its add_cell()
       * calls: the part, its ghosted displacement @p u and velocity @p v
       * (null: at rest, the quasi-static driver), the time @p t (what a
       * force that depends on the whole current configuration needs: a
       * surface's current normals, an activation field, a moving meter).
       * Collective over the part's ranks; by default nothing.
       */
      virtual void
      prepare(const Part<dim>                     &part,
              const TrilinosWrappers::MPI::Vector &u,
              const TrilinosWrappers::MPI::Vector *v,
              const double                         t)
      {
        (void)part;
        (void)u;
        (void)v;
        (void)t;
      }

      /** Add this cell's terms to @p b and, if @p K is not null, -db/du to @p
       * K. */
      virtual void
      add_cell(const CellState<dim> &state,
               Vector<double>       &b,
               FullMatrix<double>   *K) = 0;
    };

    /**
     * The elastic force b_i = -int P(F) : grad phi_i dX with F = I + grad u,
     * the material of the cell's id, its fibres and active strain (load
     * scaled), the active stress T_a, and the volumetric energy
     * U(J) = beta (J ln J - J + 1) either at every quadrature point
     * (pointwise) or of the element's mean dilatation theta = v_e / V_e
     * (P2/P0-like, Structure/Discretisation/Volumetric formulation).
     * With @p isochoric_only the law has no U(J) (the mixed formulation adds
     * it through its pressure).
     */
    /**
     * The first Piola-Kirchhoff stress P (and, with @p A, dP/dF) of a law per
     * mesh volume at the displacement gradient's F (2D: plane strain, in 3x3);
     * with a reference gradient @p G (Part::reference_gradients, nullptr:
     * none) the energy is W(F G) / det G, so P = P(F G) G^T / det G.
     * With @p in_plane_only (2D, no A) only P_ab, a, b < 2, are computed
     * (what the plane-strain force needs; the others are left 0).
     */
    template <int dim>
    void
    mesh_stress(const Material       &mat,
                const Tensor<2, dim> &F,
                const Tensor<2, dim> *G,
                const FibreFrame     &frame,
                double                gamma_f,
                double                Ta,
                Tensor<2, 3>         &P,
                Tensor<4, 3>         *A,
                bool                  in_plane_only = false);

    /** grad u at quadrature point @p q of @p fev from the cell's DoF values @p
     * u (@p comp: their components). */
    template <int dim>
    Tensor<2, dim>
    cell_gradient(const FEValues<dim>             &fev,
                  const std::vector<unsigned int> &comp,
                  const Vector<double>            &u,
                  unsigned int                     q);

    template <int dim>
    class ElasticForce : public ForceContribution<dim>
    {
    public:
      ElasticForce(const Part<dim> &part,
                   double           active_tension,
                   bool             mean_dilatation,
                   bool             isochoric_only);

      void
      add_cell(const CellState<dim> &state,
               Vector<double>       &b,
               FullMatrix<double>   *K) override;

      /**
       * The tangent moduli dP/dF at the quadrature points of the last cell
       * assembled with a tangent (for the preconditioner models of the
       * mixed formulation).
       */
      const std::vector<Tensor<4, 3>> &
      cell_tangents() const
      {
        return tangents;
      }

    private:
      const Part<dim>            &part;
      const double                active_tension;
      const bool                  mean_dilatation, isochoric_only;
      FEValues<dim>               fev;
      std::vector<Tensor<1, dim>> dN;
      std::vector<double>         g;
      FullMatrix<double>          G;
      std::vector<Tensor<4, 3>>   tangents;
    };

    /**
     * T_ij += s d(J F^-T)/dF [grad N_j] : grad N_i JxW, the derivative of the
     * cofactor J F^-T (mean dilatation, the mixed pressure, follower
     * pressure): with a_i = F^-T_{c_i} . grad N_i and b_ij = F^-T_{c_i} .
     * grad N_j, T_ij += s J (a_i a_j - b_ij b_ji) JxW, as
     * d(J F^-T)_iA / dF_jB = J (F^-T_iA F^-T_jB - F^-T_iB F^-T_jA).
     * @p comp: the component of each shape function, @p dN its gradient.
     */
    template <int dim>
    void
    add_cofactor_derivative(FullMatrix<double>                &T,
                            double                             s,
                            double                             J,
                            const Tensor<2, dim>              &FinvT,
                            const std::vector<Tensor<1, dim>> &dN,
                            const std::vector<unsigned int>   &comp,
                            double                             JxW);

    /**
     * Follower pressure on boundary ids: the traction -p J F^-T N on the
     * deformed surface, b_i = -int p J F^-T N . phi_i dA (pressure in Pa at
     * load 1, scaled by the load factor).
     */
    template <int dim>
    class FollowerPressure : public ForceContribution<dim>
    {
    public:
      FollowerPressure(const Part<dim>                      &part,
                       const std::map<unsigned int, double> &pressure);

      void
      add_cell(const CellState<dim> &state,
               Vector<double>       &b,
               FullMatrix<double>   *K) override;

    private:
      const Part<dim>                     &part;
      const std::map<unsigned int, double> pressure;
      FEFaceValues<dim>                    ffv;
    };

    /**
     * Normal springs on boundary ids (a pericardium-like support):
     * b_i = -int k (u . N) (N . phi_i) dA, k in Pa/m.
     */
    template <int dim>
    class NormalSprings : public ForceContribution<dim>
    {
    public:
      NormalSprings(const Part<dim>                      &part,
                    const std::map<unsigned int, double> &stiffness);

      void
      add_cell(const CellState<dim> &state,
               Vector<double>       &b,
               FullMatrix<double>   *K) override;

    private:
      const Part<dim>                     &part;
      const std::map<unsigned int, double> stiffness;
      FEFaceValues<dim>                    ffv;
    };

    /**
     * Tethers of the cells of some material ids to a target position
     * X_target(X) = X + @p offset (a held body, e.g. the cylinder of
     * Turek & Hron 2006): the force density kappa (X_target - x), kappa in
     * N/m^4 (Pa/m^2), b_i = int kappa (X_target - x) . phi_i dX.
     */
    template <int dim>
    class Tether : public ForceContribution<dim>
    {
    public:
      Tether(const Part<dim>                      &part,
             const std::map<unsigned int, double> &kappa,
             const Tensor<1, dim>                 &offset);

      void
      add_cell(const CellState<dim> &state,
               Vector<double>       &b,
               FullMatrix<double>   *K) override;

    private:
      const Part<dim>                     &part;
      const std::map<unsigned int, double> kappa;
      const Tensor<1, dim>                 offset;
      FEValues<dim>                        fev;
    };

    /**
     * Body damping on material ids: the force density -eta U,
     * b_i = -int eta U . phi_i dX, eta in Pa s/m^2. Its tangent with respect
     * to u is zero (it acts on the velocity).
     */
    template <int dim>
    class BodyDamping : public ForceContribution<dim>
    {
    public:
      BodyDamping(const Part<dim>                      &part,
                  const std::map<unsigned int, double> &eta);

      void
      add_cell(const CellState<dim> &state,
               Vector<double>       &b,
               FullMatrix<double>   *K) override;

    private:
      const Part<dim>                     &part;
      const std::map<unsigned int, double> eta;
      FEValues<dim>                        fev;
    };

    /**
     * The contributions of a part and the one call that adds them up.
     */
    template <int dim>
    class ForceSet
    {
    public:
      ForceSet();
      ~ForceSet();

      void
      add(std::unique_ptr<ForceContribution<dim>> contribution)
      {
        contributions.push_back(std::move(contribution));
      }

      /**
       * The nodal load vector b (owned layout, compressed) at the ghosted
       * displacement @p u and velocity @p v, time @p t and load factor
       * @p load: no solve, one pass over the locally owned cells.
       */
      void
      compute_force(const Part<dim>                     &part,
                    const TrilinosWrappers::MPI::Vector &u,
                    const TrilinosWrappers::MPI::Vector &v,
                    double                               t,
                    double                               load,
                    TrilinosWrappers::MPI::Vector       &b);

      /** Every contribution's prepare() (compute_force() calls it; the
       * Newton driver's own assembly calls it before its cell loop). */
      void
      prepare(const Part<dim>                     &part,
              const TrilinosWrappers::MPI::Vector &u,
              const TrilinosWrappers::MPI::Vector *v,
              const double                         t)
      {
        for (auto &c : contributions)
          c->prepare(part, u, v, t);
      }

      /** Add every contribution's terms on one cell (for the Newton driver's
       * own assembly). */
      void
      add_cell(const CellState<dim> &state,
               Vector<double>       &b,
               FullMatrix<double>   *K)
      {
        for (auto &c : contributions)
          c->add_cell(state, b, K);
      }

    private:
      /** Whether @p v has the layout of the part's reference positions (a local
       * check). */
      static bool
      has_part_layout(const Part<dim>                     &part,
                      const TrilinosWrappers::MPI::Vector &v);

      std::vector<std::unique_ptr<ForceContribution<dim>>> contributions;
      /** The cells' loads summed on the part's ghosted layout (Part::local),
       * then exported to the owners. */
      std::unique_ptr<Epetra_Vector> sums;
    };

  } // namespace structure
} // namespace ifed

#endif
