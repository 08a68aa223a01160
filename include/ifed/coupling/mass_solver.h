// ifed-heart: solves with the consistent mass matrix of a vector-valued
// part, as one scalar matrix applied to all components at once.
#ifndef ifed_coupling_mass_solver_h
#define ifed_coupling_mass_solver_h

#include <deal.II/lac/trilinos_sparse_matrix.h>
#include <deal.II/lac/trilinos_vector.h>

#include <ifed/structure/part.h>

#include <memory>
#include <vector>

class Epetra_Import;
class Epetra_Vector;

namespace ifed
{
  namespace coupling
  {
    /**
     * M x = b for the consistent mass matrix of unit density of a part's
     * vector space, whose components do not couple: M = M_s (x) I with M_s
     * the scalar mass matrix. M_s is stored once per rank over its owned
     * nodes (rows) and their neighbours (columns, ghosts after the owned
     * ones), the vectors node-major, so a product reads each entry once for
     * all dim components. CG, the same iteration on any number of ranks
     * (the answers differ by round-off only), preconditioned by the exact
     * inverse of M_s (one iteration) when each rank's rows couple only to
     * its own (one rank, or whole pieces per rank) and their profile
     * Cholesky factor in reverse Cuthill-McKee order is small (at most
     * `max_profile_ratio` times the block's nonzeros, as for 2D parts),
     * else by M_s's diagonal.
     */
    template <int dim>
    class MassSolver
    {
    public:
      MassSolver();
      ~MassSolver();
      /**
       * Assemble the consistent mass matrix of @p part with the Gauss rule of
       * @p quadrature_points per direction and keep M_s (its component-0
       * rows); @p allow_factor = false keeps the diagonal preconditioner.
       * Collective.
       */
      void
      initialize(const structure::Part<dim> &part,
                 unsigned int                quadrature_points,
                 bool                        allow_factor = true);

      /**
       * Solve to |b - M x| <= @p relative_tolerance |b| from the first
       * guess in @p x; returns the CG iterations.
       */
      unsigned int
      solve(const dealii::TrilinosWrappers::MPI::Vector &b,
            dealii::TrilinosWrappers::MPI::Vector       &x,
            double                                       relative_tolerance);

      /** Whether the preconditioner is the factor of the rank's block (on every
       * rank: a collective choice). */
      bool
      uses_factor() const
      {
        return use_factor;
      }

      /**
       * A factor this many times the block's nonzeros costs one solve about
       * as much as ten CG iterations with the diagonal (the fewest seen on
       * the coupling's mass systems), so beyond it the diagonal is chosen.
       */
      static constexpr double max_profile_ratio = 10.0;

    private:
      /** M_s from the assembled @p M. */
      void
      take_scalar_matrix(const structure::Part<dim>                   &part,
                         const dealii::TrilinosWrappers::SparseMatrix &M,
                         bool allow_factor);
      /** The profile Cholesky factor of the rank's block in reverse
       * Cuthill-McKee order, if allowed and small enough. */
      void
      factorize_own_block(bool allow_factor);
      /** z = P r on the owned nodes: the factor's solve, or the diagonal. */
      void
      precondition(const std::vector<double> &r, std::vector<double> &z);
      /** q = M_s p on the owned nodes (p with its ghost nodes filled). */
      void
      multiply(std::vector<double> &p, std::vector<double> &q);
      /** The ghost-node entries of @p p from their owners. */
      void
      fill_ghosts(std::vector<double> &p);
      double
      dot(const std::vector<double> &a, const std::vector<double> &b) const;

      MPI_Comm    comm;
      std::size_t n_owned = 0,
                  n_nodes = 0;      ///< owned nodes, owned + ghost nodes
      std::vector<int> owned_lid;   ///< [n dim + c]: LID in an owned vector
      std::vector<int> ghosted_lid; ///< [n dim + c]: LID in a ghosted vector
      std::vector<std::size_t>  row_start;
      std::vector<unsigned int> column;
      std::vector<double>       value, inverse_diagonal;
      std::vector<double>       b, x, r, z, p,
        q; ///< CG on node-major arrays (x, p with ghosts)
      std::unique_ptr<Epetra_Vector> owned_values, ghosted_values;
      std::unique_ptr<Epetra_Import> importer; ///< owned -> ghosted
      bool                           has_ghosts = false;
      // the factor L L^T of the owned block, rows in the new order: row i
      // holds L(i, profile_first[i] ... i) from profile_start[i]
      bool                      use_factor = false;
      std::vector<unsigned int> new_of_old, profile_first;
      std::vector<std::size_t>  profile_start;
      std::vector<double>       factor, permuted;
    };
  } // namespace coupling
} // namespace ifed

#endif
