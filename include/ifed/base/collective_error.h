// ifed-heart: one failure found on some ranks, raised on every rank.
#ifndef ifed_base_collective_error_h
#define ifed_base_collective_error_h

#include <deal.II/base/mpi.h>

#include <string>

namespace ifed
{
  /**
   * If @p message is not empty on some rank, throw Error with the message of
   * the lowest such rank on every rank, so that all ranks stop together (no
   * rank left waiting in a collective call) and report what one rank
   * found, the same whichever rank prints it. Collective.
   */
  template <class Error>
  void
  throw_on_every_rank(const std::string &message, const MPI_Comm comm)
  {
    const unsigned int n_ranks = dealii::Utilities::MPI::n_mpi_processes(comm);
    const unsigned int first   = dealii::Utilities::MPI::min(
      message.empty() ? n_ranks
                      : dealii::Utilities::MPI::this_mpi_process(comm),
      comm);
    if (first < n_ranks)
      throw Error(dealii::Utilities::MPI::broadcast(comm, message, first));
  }
} // namespace ifed

#endif
