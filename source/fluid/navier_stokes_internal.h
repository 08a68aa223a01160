#ifndef ifed_fluid_navier_stokes_internal_h
#define ifed_fluid_navier_stokes_internal_h

#include <deal.II/base/mpi.h>

#include <ifed/base/exceptions.h>
#include <ifed/fluid/navier_stokes.h>

#include <functional>
#include <string>

// Helpers of NavierStokes shared by its source files (not installed).

namespace ifed
{
  namespace fluid
  {
    namespace internal
    {
      inline double
      seconds()
      {
        return MPI_Wtime();
      }

      // f(id, d) for every owned cell id, with d = sum over c of
      // u_c(upper face) - u_c(lower face) (h times the divergence; the
      // ghosts of u filled), row by row
      template <int dim, typename F>
      void
      for_each_divergence(const Layout                             &grid,
                          const std::array<std::vector<double>, 3> &u,
                          const F                                  &f)
      {
        Index3 b, e;
        grid.owned_range(-1, b, e);
        for (int k = b[2]; k < e[2]; ++k)
          for (int j = b[1]; j < e[1]; ++j)
            {
              const std::size_t row = grid.index(b[0], j, k);
              for (int i = 0; i < e[0] - b[0]; ++i)
                {
                  const std::size_t id  = row + i;
                  double            div = 0;
                  for (unsigned int c = 0; c < dim; ++c)
                    div += u[c][id + grid.stride[c]] - u[c][id];
                  f(id, div);
                }
            }
      }

      // Output that some ranks write: a failure on one rank stops all of
      // them (every rank calls this, so the collectives stay matched).
      inline void
      collective_output(MPI_Comm                     comm,
                        const bool                   active,
                        const std::string           &directory,
                        const std::function<void()> &write)
      {
        std::string message;
        if (active)
          {
            try
              {
                write();
              }
            catch (const std::exception &e)
              {
                message = e.what();
                if (message.empty())
                  message = "unknown error";
              }
          }
        int failed = message.empty() ? 0 : 1;
        MPI_Allreduce(MPI_IN_PLACE, &failed, 1, MPI_INT, MPI_MAX, comm);
        if (failed)
          throw InputError(
            "Fluid: cannot write the output in <" + directory + ">: " +
            (message.empty() ? std::string("another rank failed") : message));
      }
    } // namespace internal
  }   // namespace fluid
} // namespace ifed

#endif
