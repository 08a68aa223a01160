#include <deal.II/base/mpi.h>

#include <ifed/base/binary_io.h>
#include <ifed/base/exceptions.h>
#include <ifed/coupling/immersed_scene.h>

#include <algorithm>

namespace ifed
{
  namespace coupling
  {
    using namespace dealii;

    template <int dim>
    ImmersedScene<dim>::ImmersedScene(
      const std::vector<PartSpecification> &specifications,
      const bool                            named,
      const fluid::FluidParameters         &fluid_parameters,
      const MPI_Comm                        comm,
      ConditionalOStream                   &log)
        : named(named)
        , fp(fluid_parameters)
        , comm(comm)
        , levels(fp,
                 comm,
                 Utilities::MPI::this_mpi_process(comm) == 0 ? log.get_stream()
                                                             : quiet)
        , scheme(std::make_unique<ExplicitMidpoint<dim>>())
    {
      for (const auto &s : specifications)
        naming_the_part(s.name, [&]() {
          parts.push_back(std::make_unique<ImmersedPart<dim>>(
            s.name, named, s.structure, fp, s.coupling, levels, comm, log));
        });
    }

    template <int dim>
    template <typename F>
    void
    ImmersedScene<dim>::naming_the_part(const std::string &name,
                                        const F           &f) const
    {
      if (!named)
        return f();
      try
        {
          f();
        }
      catch (const InputError &e)
        {
          const std::string message = e.what();
          for (const std::string &own : {"part " + name, "Structure/" + name})
            if (message.compare(0, own.size(), own) == 0)
              throw;
          throw InputError("Structure/" + name + ": " + message);
        }
    }

    template <int dim>
    ImmersedScene<dim>::~ImmersedScene() = default;

    template <int dim>
    void
    ImmersedScene<dim>::setup()
    {
      scheme->check_time_step(fp.time_step, parts);
      for (const auto &part : parts)
        naming_the_part(part->name(), [&]() { part->setup_structure(); });
      check_parts_disjoint();
      levels.setup();
      levels.start_run(true);
      // every part spreads into the box widened by the widest kernel's
      // reach: one accumulation of the ghost bands for all
      int reach = 0;
      for (const auto &part : parts)
        reach = std::max(reach, part->kernel_reach());
      for (const auto &part : parts)
        part->setup_coupling(reach);
    }

    template <int dim>
    void
    ImmersedScene<dim>::check_parts_disjoint() const
    {
      for (std::size_t a = 0; a < parts.size(); ++a)
        {
          if (parts.size() < 2)
            break;
          const auto nodes = parts[a]->all_reference_nodes();
          for (std::size_t b = 0; b < parts.size(); ++b)
            if (b != a)
              {
                const auto n = parts[b]->count_points_inside(nodes);
                require(n == 0,
                        "Structure/Parts: the parts " + parts[a]->name() +
                          " and " + parts[b]->name() +
                          " overlap at the start: " + std::to_string(n) +
                          " nodes of " + parts[a]->name() +
                          " lie inside cells of " + parts[b]->name() +
                          " (reference meshes); immersed parts must be "
                          "disjoint");
              }
        }
    }

    template <int dim>
    void
    ImmersedScene<dim>::advance()
    {
      try
        {
          scheme->advance(parts, levels);
        }
      catch (const InputError &)
        {
          // keep every part's series, not only the failing one's
          for (const auto &part : parts)
            part->flush_series();
          throw;
        }
    }

    template <int dim>
    void
    ImmersedScene<dim>::finish()
    {
      levels.finish_run();
      for (const auto &part : parts)
        part->finish();
    }

    template <int dim>
    std::string
    ImmersedScene<dim>::part_key(const ImmersedPart<dim> &p,
                                 const std::string       &key) const
    {
      const std::string structure = "structure_";
      if (key.compare(0, structure.size(), structure) == 0)
        return p.name() + "_" + key.substr(structure.size());
      return p.name() + "_" + key;
    }

    template <int dim>
    void
    ImmersedScene<dim>::fill_summary(Summary &s) const
    {
      levels.fill_summary(s);
      s.set("fsi_steps", double(parts[0]->steps()));
      if (named)
        s.set("parts", double(parts.size()));
      for (const auto &part : parts)
        if (!named)
          part->fill_summary(s);
        else
          {
            Summary own;
            part->fill_summary(own);
            s.add_renamed(own, [&](const std::string &key) {
              return part_key(*part, key);
            });
          }
      // |sum_x f h^dim - sum_i b_i| / sum_i |b_i|, the largest over the steps
      s.set("spread_force_error_max", scheme->max_spread_error());
      std::array<double, 5> own{};
      for (const auto &part : parts)
        {
          const auto seconds = part->seconds();
          for (unsigned int k = 0; k < 5; ++k)
            own[k] += seconds[k];
        }
      double t[6] = {
        own[0], own[1], scheme->fluid_seconds(), own[2], own[3], own[4]};
      MPI_Allreduce(MPI_IN_PLACE, t, 6, MPI_DOUBLE, MPI_MAX, comm);
      const double n = std::max(1u, parts[0]->steps());
      s.set("fsi_force_seconds_per_step", t[0] / n);
      s.set("fsi_spread_seconds_per_step", t[1] / n);
      s.set("fsi_fluid_seconds_per_step", t[2] / n);
      s.set("fsi_interpolation_seconds_per_step", t[3] / n);
      // the interaction points, their routing and their stencils (twice per
      // step)
      s.set("fsi_routing_seconds_per_step", t[4] / n);
      // elemental: the mass solves (within spread and interpolation)
      s.set("fsi_mass_solve_seconds_per_step", t[5] / n);
    }

    template <int dim>
    void
    ImmersedScene<dim>::save_state(std::ostream &out) const
    {
      levels.save_state(out);
      for (const auto &part : parts)
        {
          if (named)
            binary::write(out, part->name());
          part->save_state(out, scheme->max_spread_error());
        }
    }

    template <int dim>
    void
    ImmersedScene<dim>::load_state(std::istream &in)
    {
      levels.load_state(in);
      for (const auto &part : parts)
        {
          if (named)
            {
              std::string name;
              binary::read(in, name);
              require(bool(in) && name == part->name(),
                      "its record of part " + part->name() + " holds <" + name +
                        ">: it was written with other Structure/Parts");
            }
          scheme->set_max_spread_error(part->load_state(in));
        }
    }

    template class ImmersedScene<2>;
    template class ImmersedScene<3>;
  } // namespace coupling
} // namespace ifed
