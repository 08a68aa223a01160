#ifndef ifed_structure_direct_solver_h
#define ifed_structure_direct_solver_h

#include <memory>
#include <vector>

#include <mpi.h>

class Epetra_CrsMatrix;
class Epetra_Map;
class Epetra_Import;
class Epetra_MultiVector;
class Epetra_LinearProblem;
class Amesos_BaseSolver;

namespace ifed
{
  namespace structure
  {
    /**
     * A sparse direct solver (MUMPS through Amesos) for a distributed
     * Trilinos matrix. The analysis (ordering, symbolic factorisation) is
     * done once for the matrix's fixed sparsity, a numeric factorisation for
     * each new set of values.
     *
     * MUMPS factorises on several processes with dynamic scheduling, so its
     * round-off changes from run to run. By default the matrix is therefore
     * gathered on rank 0 and factorised there by a one-process MUMPS, the
     * very path of a one-rank run: the same input gives the same bits on
     * any number of ranks. With @p distributed, MUMPS works on all ranks
     * (faster on large meshes, reproducible only to round-off).
     */
    class DirectSolver
    {
    public:
      DirectSolver(const Epetra_CrsMatrix &matrix,
                   bool                    distributed,
                   MPI_Comm                comm);
      ~DirectSolver();

      /** Factorises the matrix's current values; false (on every rank) if
       * MUMPS fails, e.g. for a singular matrix. */
      bool
      factorize();

      /** Solves A x = b with the last factorisation; false on every rank if
       * MUMPS fails. */
      bool
      solve(const Epetra_MultiVector &b, Epetra_MultiVector &x);

    private:
      void
      gather_values();

      const Epetra_CrsMatrix &matrix;
      const bool              gathered;
      MPI_Comm                comm;
      // only when gathered: all rows on rank 0, and rank 0's serial copy
      std::unique_ptr<Epetra_Map>       rank0_map;
      std::unique_ptr<Epetra_Import>    to_rank0;
      std::unique_ptr<Epetra_CrsMatrix> rank0_matrix;
      std::unique_ptr<Epetra_Map>       serial_map;
      std::unique_ptr<Epetra_CrsMatrix> serial_matrix;
      // the MUMPS problem: on the matrix itself, or on serial_matrix
      std::unique_ptr<Epetra_LinearProblem> problem;
      std::unique_ptr<Amesos_BaseSolver>    solver;
    };
  } // namespace structure
} // namespace ifed

#endif
