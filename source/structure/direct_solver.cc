#include <deal.II/base/mpi.h>

#include <ifed/base/exceptions.h>
#include <ifed/structure/direct_solver.h>

#include <Amesos.h>
#include <Amesos_BaseSolver.h>
#include <Epetra_CrsMatrix.h>
#include <Epetra_Import.h>
#include <Epetra_LinearProblem.h>
#include <Epetra_Map.h>
#include <Epetra_MpiComm.h>
#include <Epetra_MultiVector.h>

namespace ifed
{
  namespace structure
  {
    namespace
    {
      bool
      fails_on_any_rank(const int status, const MPI_Comm comm)
      {
        return dealii::Utilities::MPI::max(status != 0 ? 1 : 0, comm) > 0;
      }
    } // namespace

    DirectSolver::DirectSolver(const Epetra_CrsMatrix &matrix,
                               const bool              distributed,
                               const MPI_Comm          comm)
        : matrix(matrix)
        , gathered(!distributed &&
                   dealii::Utilities::MPI::n_mpi_processes(comm) > 1)
        , comm(comm)
    {
      const bool root = dealii::Utilities::MPI::this_mpi_process(comm) == 0;
      if (gathered)
        {
          // every row on rank 0, in the global numbering
          const int n = matrix.NumGlobalRows();
          rank0_map =
            std::make_unique<Epetra_Map>(n, root ? n : 0, 0, matrix.Comm());
          to_rank0 =
            std::make_unique<Epetra_Import>(*rank0_map, matrix.RowMap());
          rank0_matrix =
            std::make_unique<Epetra_CrsMatrix>(Copy, *rank0_map, 0);
          rank0_matrix->Import(matrix, *to_rank0, Insert);
          rank0_matrix->FillComplete();
          if (root)
            {
              // the same rows as a matrix of rank 0 alone (MUMPS needs an MPI
              // comm)
              const Epetra_MpiComm serial(MPI_COMM_SELF);
              serial_map = std::make_unique<Epetra_Map>(n, 0, serial);
              std::vector<int> lengths(n);
              for (int r = 0; r < n; ++r)
                lengths[r] = rank0_matrix->NumMyEntries(r);
              serial_matrix = std::make_unique<Epetra_CrsMatrix>(Copy,
                                                                 *serial_map,
                                                                 lengths.data(),
                                                                 true);
              std::vector<int> columns;
              for (int r = 0; r < n; ++r)
                {
                  int     length;
                  double *values;
                  int    *local_columns;
                  rank0_matrix->ExtractMyRowView(r,
                                                 length,
                                                 values,
                                                 local_columns);
                  columns.resize(length);
                  for (int k = 0; k < length; ++k)
                    columns[k] = rank0_matrix->ColMap().GID(local_columns[k]);
                  serial_matrix->InsertGlobalValues(r,
                                                    length,
                                                    values,
                                                    columns.data());
                }
              serial_matrix->FillComplete();
            }
        }

      problem    = std::make_unique<Epetra_LinearProblem>();
      int status = 0;
      if (!gathered || root)
        {
          problem->SetOperator(gathered
                                 ? serial_matrix.get()
                                 : const_cast<Epetra_CrsMatrix *>(&matrix));
          Amesos factory;
          solver.reset(factory.Create("Amesos_Mumps", *problem));
          status = solver == nullptr ? 1 : 0;
        }
      require(!fails_on_any_rank(status, comm),
              "Structure/Nonlinear solver/Linear solver = direct: this "
              "Trilinos has no MUMPS (Amesos_Mumps); use Linear solver = amg");
      if (!gathered || root)
        status = solver->SymbolicFactorization();
      require(!fails_on_any_rank(status, comm),
              "Structure/Nonlinear solver/Linear solver = direct: the MUMPS "
              "analysis failed");
    }

    DirectSolver::~DirectSolver() = default;

    void
    DirectSolver::gather_values()
    {
      rank0_matrix->PutScalar(0);
      rank0_matrix->Import(matrix, *to_rank0, Add);
      if (!serial_matrix)
        return;
      for (int r = 0; r < serial_matrix->NumMyRows(); ++r)
        {
          int     length, serial_length;
          double *values, *serial_values;
          int    *columns, *serial_columns;
          rank0_matrix->ExtractMyRowView(r, length, values, columns);
          serial_matrix->ExtractMyRowView(r,
                                          serial_length,
                                          serial_values,
                                          serial_columns);
          // both rows list the same global columns in the same order
          Assert(serial_length == length, dealii::ExcInternalError());
          for (int k = 0; k < length; ++k)
            {
              Assert(rank0_matrix->ColMap().GID(columns[k]) ==
                       serial_matrix->ColMap().GID(serial_columns[k]),
                     dealii::ExcInternalError());
              serial_values[k] = values[k];
            }
        }
    }

    bool
    DirectSolver::factorize()
    {
      if (gathered)
        gather_values();
      int status = 0;
      if (solver)
        status = solver->NumericFactorization();
      return !fails_on_any_rank(status, comm);
    }

    bool
    DirectSolver::solve(const Epetra_MultiVector &b, Epetra_MultiVector &x)
    {
      int status = 0;
      if (!gathered)
        {
          problem->SetLHS(&x);
          problem->SetRHS(const_cast<Epetra_MultiVector *>(&b));
          status = solver->Solve();
          return !fails_on_any_rank(status, comm);
        }
      Epetra_MultiVector rank0_b(*rank0_map, b.NumVectors());
      Epetra_MultiVector rank0_x(*rank0_map, b.NumVectors());
      rank0_b.Import(b, *to_rank0, Insert);
      if (solver)
        {
          // views of rank 0's rows as vectors of the serial map
          Epetra_MultiVector serial_b(View,
                                      *serial_map,
                                      rank0_b.Values(),
                                      rank0_b.Stride(),
                                      b.NumVectors());
          Epetra_MultiVector serial_x(View,
                                      *serial_map,
                                      rank0_x.Values(),
                                      rank0_x.Stride(),
                                      b.NumVectors());
          problem->SetLHS(&serial_x);
          problem->SetRHS(&serial_b);
          status = solver->Solve();
        }
      if (fails_on_any_rank(status, comm))
        return false;
      x.Export(rank0_x, *to_rank0, Insert);
      return true;
    }
  } // namespace structure
} // namespace ifed
