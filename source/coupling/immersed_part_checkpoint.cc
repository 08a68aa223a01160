#include <ifed/base/binary_io.h>
#include <ifed/coupling/immersed_part.h>

#include <Epetra_Vector.h>

namespace ifed
{
  namespace coupling
  {
    using namespace dealii;

    template <int dim>
    void
    ImmersedPart<dim>::save_state(std::ostream &out,
                                  const double  spread_error) const
    {
      using binary::write;
      using binary::write_owned;
      for (const auto *v :
           {&displacement, &velocity, &half_velocity, &force_density})
        write_owned(out, *v);
      for (const auto *h :
           {&force_density_history, &half_velocity_history, &velocity_history})
        {
          write(out, h->n_solutions);
          if (h->n_solutions > 0)
            write_owned(out, h->previous);
        }
      for (const unsigned int v : {n_steps, vtu_count})
        write(out, v);
      for (const unsigned long long v : {mass_cg_iterations, mass_solves})
        write(out, v);
      for (const double v : {initial_measure,
                             initial_enclosed,
                             max_total_force,
                             max_load,
                             spread_error,
                             load_size,
                             max_measure_drift,
                             max_enclosed_drift,
                             min_J,
                             averaged_time})
        write(out, v);
      for (const auto *v : {&last_total_force,
                            &force_integral,
                            &last_traction,
                            &traction_integral})
        write(out, *v);
      if (excess_mass)
        excess_mass->save_state(out);
      // rank 0: the series rows and the output records
      binary::write_rows_and_records(out, series.all_rows(), output.records);
    }

    template <int dim>
    double
    ImmersedPart<dim>::load_state(std::istream &in)
    {
      double spread_error = 0;
      using binary::read;
      using binary::read_owned;
      for (auto *v : {&displacement, &velocity, &half_velocity, &force_density})
        read_owned(in, *v);
      end_momentum_known = false;
      for (auto *h :
           {&force_density_history, &half_velocity_history, &velocity_history})
        {
          read(in, h->n_solutions);
          if (h->n_solutions > 0)
            {
              h->previous.reinit(part.owned, comm);
              read_owned(in, h->previous);
            }
        }
      for (unsigned int *v : {&n_steps, &vtu_count})
        read(in, *v);
      for (unsigned long long *v : {&mass_cg_iterations, &mass_solves})
        read(in, *v);
      for (double *v : {&initial_measure,
                        &initial_enclosed,
                        &max_total_force,
                        &max_load,
                        &spread_error,
                        &load_size,
                        &max_measure_drift,
                        &max_enclosed_drift,
                        &min_J,
                        &averaged_time})
        read(in, *v);
      for (auto *v : {&last_total_force,
                      &force_integral,
                      &last_traction,
                      &traction_integral})
        read(in, *v);
      if (excess_mass)
        excess_mass->load_state(in);
      std::vector<std::vector<double>> rows;
      binary::read_rows_and_records(in, rows, output.records);
      series.set_rows(rows);
      return spread_error;
    }

    template <int dim>
    std::string
    ImmersedPart<dim>::state_checksum() const
    {
      // the owned entries of each rank, hashed in rank order
      std::uint64_t h = binary::fnv1a(nullptr, 0);
      for (const auto *v : {&displacement, &velocity})
        h = binary::fnv1a(v->trilinos_vector()[0],
                          v->locally_owned_size() * sizeof(double),
                          h);
      return binary::checksum_over_ranks(h, comm);
    }

#define IFED_INSTANTIATE(dim)                                             \
  template void ImmersedPart<dim>::save_state(std::ostream &out,          \
                                              const double  spread_error) \
    const;                                                                \
  template double      ImmersedPart<dim>::load_state(std::istream &in);   \
  template std::string ImmersedPart<dim>::state_checksum() const;

    IFED_INSTANTIATE(2)
    IFED_INSTANTIATE(3)
#undef IFED_INSTANTIATE
  } // namespace coupling
} // namespace ifed
