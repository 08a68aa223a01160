// ifed-heart: the fluid on a coarse grid with a refined box nested in it.
#include <deal.II/base/mpi.h>

#include <ifed/base/binary_io.h>
#include <ifed/base/exceptions.h>
#include <ifed/base/strings.h>
#include <ifed/fluid/nested_grids.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>

namespace ifed
{
  namespace fluid
  {
    namespace
    {
      /** The coarse face index of @p x along a direction (InputError unless @p
       * x is on a face). */
      int
      face_index(const double       x,
                 const double       lower,
                 const double       h,
                 const std::string &name)
      {
        const double s = (x - lower) / h;
        const int    i = int(std::lround(s));
        if (std::abs(s - i) > 1e-6)
          {
            std::ostringstream m;
            m << name << ": " << x
              << " is not on a face of the coarse grid (h = " << h
              << "; the nearest are " << lower + std::floor(s) * h << " and "
              << lower + std::ceil(s) * h << ")";
            throw InputError(m.str());
          }
        return i;
      }

      /** Each rank's list for each other rank, delivered: result[r] is what
       * rank r sent this one (collective). */
      std::vector<std::vector<int>>
      exchange_lists(const std::vector<std::vector<int>> &to, MPI_Comm comm)
      {
        const int        n = int(to.size());
        std::vector<int> counts(n), displ(n + 1, 0), flat;
        for (int r = 0; r < n; ++r)
          {
            counts[r]    = int(to[r].size());
            displ[r + 1] = displ[r] + counts[r];
            flat.insert(flat.end(), to[r].begin(), to[r].end());
          }
        std::vector<int> in_counts(n), in_displ(n + 1, 0);
        MPI_Alltoall(
          counts.data(), 1, MPI_INT, in_counts.data(), 1, MPI_INT, comm);
        for (int r = 0; r < n; ++r)
          in_displ[r + 1] = in_displ[r] + in_counts[r];
        std::vector<int> in(in_displ[n]);
        MPI_Alltoallv(flat.data(),
                      counts.data(),
                      displ.data(),
                      MPI_INT,
                      in.data(),
                      in_counts.data(),
                      in_displ.data(),
                      MPI_INT,
                      comm);
        std::vector<std::vector<int>> from(n);
        for (int r = 0; r < n; ++r)
          from[r].assign(in.begin() + in_displ[r],
                         in.begin() + in_displ[r + 1]);
        return from;
      }

      /**
       * outgoing[q] sent to ranks[q] and incoming[q] (sized by the caller)
       * received from it, for every rank but this one (@p me).
       */
      void
      exchange_values(const std::vector<int>           &ranks,
                      const int                         me,
                      const int                         tag,
                      std::vector<std::vector<double>> &outgoing,
                      std::vector<std::vector<double>> &incoming,
                      MPI_Comm                          comm)
      {
        std::vector<MPI_Request> requests;
        for (std::size_t q = 0; q < ranks.size(); ++q)
          {
            if (ranks[q] == me)
              continue;
            if (!incoming[q].empty())
              MPI_Irecv(incoming[q].data(),
                        int(incoming[q].size()),
                        MPI_DOUBLE,
                        ranks[q],
                        tag,
                        comm,
                        &requests.emplace_back());
            if (!outgoing[q].empty())
              MPI_Isend(outgoing[q].data(),
                        int(outgoing[q].size()),
                        MPI_DOUBLE,
                        ranks[q],
                        tag,
                        comm,
                        &requests.emplace_back());
          }
        MPI_Waitall(int(requests.size()), requests.data(), MPI_STATUSES_IGNORE);
      }
    } // namespace

    template <int dim>
    NestedGrids<dim>::NestedGrids(const FluidParameters &parameters,
                                  MPI_Comm               comm_,
                                  std::ostream          &log_)
        : prm(parameters)
        , comm(comm_)
        , log(log_)
        , coarse(parameters, comm_, log_)
        , ratio(parameters.refinement.ratio)
    {
      if (ratio > 1)
        fine = std::make_unique<NavierStokes<dim>>(box_parameters(parameters),
                                                   comm_,
                                                   log_);
    }

    template <int dim>
    FluidParameters
    NestedGrids<dim>::box_parameters(const FluidParameters &c)
    {
      const std::string where = "Fluid/Refinement";
      FluidParameters   f     = c;
      for (unsigned int d = 0; d < dim; ++d)
        {
          const std::string axis(1, char('x' + d));
          require(c.refinement.lower[d] >= c.lower[d] - 1e-12 * c.h &&
                    c.refinement.upper[d] <= c.upper[d] + 1e-12 * c.h &&
                    c.refinement.upper[d] > c.refinement.lower[d],
                  where +
                    "/Box lower and Box upper: the box must lie in the domain "
                    "with upper > lower (in " +
                    axis + ")");
          box_begin[d]        = face_index(c.refinement.lower[d],
                                    c.lower[d],
                                    c.h,
                                    where + "/Box lower (" + axis + ")");
          box_end[d]          = face_index(c.refinement.upper[d],
                                  c.lower[d],
                                  c.h,
                                  where + "/Box upper (" + axis + ")");
          f.cells[d]          = int(ratio) * (box_end[d] - box_begin[d]);
          f.lower[d]          = c.lower[d] + box_begin[d] * c.h;
          f.upper[d]          = c.lower[d] + box_end[d] * c.h;
          const bool at_lower = box_begin[d] == 0,
                     at_upper = box_end[d] == c.cells[d];
          if (c.periodic[d])
            {
              spans[d] = at_lower && at_upper;
              require(spans[d] ||
                        (box_begin[d] >= 2 && box_end[d] <= c.cells[d] - 2),
                      where + ": in the periodic direction " + axis +
                        " the box spans the domain or keeps 2 coarse cells "
                        "from its ends");
              if (spans[d])
                continue;
            }
          for (unsigned int hi = 0; hi < 2; ++hi)
            {
              const unsigned int side = 2 * d + hi;
              if (hi ? at_upper : at_lower)
                {
                  require(c.side_type[side] == "wall",
                          where + ": the box reaches the " + c.side_type[side] +
                            " side " + side_name(side) +
                            "; keep it inside the domain or at walls");
                  for (const auto &r : c.regions)
                    require(r.side != side,
                            where + ": the box reaches side " +
                              std::string(side_name(side)) +
                              ", which has the open region <" + r.name + ">");
                  on_wall[side] = true;
                }
              else
                {
                  nested[side]          = true;
                  f.side_type[side]     = "wall";
                  f.side_velocity[side] = dim == 2 ? "0; 0" : "0; 0; 0";
                }
            }
        }
      require(
        std::find(nested.begin(), nested.end(), true) != nested.end(),
        where +
          ": the box is the whole domain; refine with Fluid/Cells instead");
      f.h = c.h / ratio;
      for (unsigned int d = 0; d < dim; ++d)
        f.periodic[d] = spans[d];
      require(
        trim(c.source).empty(),
        where +
          ": a Fluid/Source (divergence) with a refined box is not supported "
          "(the box's inflow must balance)");
      for (const auto &s : c.pressure_sources)
        {
          bool apart = false;
          for (unsigned int d = 0; d < dim; ++d)
            apart = apart || s.centre[d] + s.radius <= f.lower[d] ||
                    s.centre[d] - s.radius >= f.upper[d];
          require(apart,
                  where + ": the pressure source <" + s.name +
                    "> reaches into the refined box");
        }
      f.regions.clear();
      f.windkessels.clear();
      f.pressure_sources.clear();
      f.flow_meters.clear();
      f.flux_regions.clear();
      f.centreline_profiles = false;
      f.reference_profiles.clear();
      f.probes.clear();
      f.probe_names.clear();
      for (std::size_t q = 0; q < c.probes.size(); ++q)
        {
          bool inside = true;
          for (unsigned int d = 0; d < dim; ++d)
            inside = inside && c.probes[q][d] > f.lower[d] &&
                     c.probes[q][d] < f.upper[d];
          if (inside)
            {
              f.probes.push_back(c.probes[q]);
              f.probe_names.push_back(c.probe_names[q]);
            }
        }
      f.refinement       = RefinementSpec();
      f.progress_line    = false;
      f.output_directory = c.output_directory + "/level1";
      return f;
    }

    template <int dim>
    void
    NestedGrids<dim>::setup()
    {
      coarse.setup();
      if (!fine)
        return;
      // the box's side values: from the coarse state once the box has its
      // layout (zero while it sets up)
      // nested sides: every component; walls of the domain: the normal one
      // (the coarse grid's fluxes through them, so the box's inflow is its)
      std::array<std::array<bool, 6>, 3> provided{};
      for (unsigned int c = 0; c < dim; ++c)
        for (unsigned int side = 0; side < 2 * dim; ++side)
          provided[c][side] = nested[side] || (on_wall[side] && side / 2 == c);
      fine->set_boundary_provider(
        provided,
        [this](double               time,
               unsigned int         c,
               unsigned int         side,
               std::vector<double> &plane) {
          if (planes_new.empty())
            return;
          for (std::size_t s = 0; s < plane_slots.size(); ++s)
            if (plane_slots[s][0] == c && plane_slots[s][1] == side)
              {
                AssertThrow(plane.size() == planes_new[s].size(),
                            dealii::ExcInternalError());
                const double theta =
                  t_new > t_old ? (time - t_old) / (t_new - t_old) : 1.0;
                for (std::size_t m = 0; m < plane.size(); ++m)
                  plane[m] =
                    (1 - theta) * planes_old[s][m] + theta * planes_new[s][m];
                return;
              }
        });
      fine->setup();
      setup_restrictions();
      setup_planes();
      sample_planes(planes_new);
      planes_old = planes_new;
      t_old = t_new = coarse.time();
      fine->velocity_changed(true);
      restrict_velocity(fine->state().u, coarse.velocity_for_update());
      coarse.velocity_changed(false);
      match_pressure();
      log << "Fluid: refined box " << ratio << "x over coarse cells";
      for (unsigned int d = 0; d < dim; ++d)
        log << (d ? " x " : " ") << "[" << box_begin[d] << ", " << box_end[d]
            << ")";
      log << ", output in " << prm.output_directory << "/level1/\n";
    }

    template <int dim>
    typename NestedGrids<dim>::Stencil
    NestedGrids<dim>::plane_stencil(
      const unsigned int                  c,
      const unsigned int                  side,
      const std::array<double, 3>        &q,
      SampleIndex                        &sample_of,
      std::vector<std::array<double, 3>> &mine) const
    {
      // a combination of coarse values of component c at their own positions
      // (one sample per coarse entry of a rank): tangential components
      // quadratic, the normal one keeping the coarse fluxes
      const double       H = prm.h;
      const unsigned int d = side / 2;
      Stencil            st;
      auto               add =
        [&](const std::array<std::vector<std::pair<int, double>>, 3> &terms) {
          for (const auto &[k, wk] : terms[2])
            for (const auto &[j, wj] : terms[1])
              for (const auto &[i, wi] : terms[0])
                {
                  const std::array<int, 3> key{{i, j, k}};
                  auto                     found = sample_of.find(key);
                  if (found == sample_of.end())
                    {
                      std::array<double, 3> x{{0, 0, 0}};
                      for (unsigned int e = 0; e < dim; ++e)
                        x[e] =
                          prm.lower[e] + (key[e] + (e == c ? 0.0 : 0.5)) * H;
                      found = sample_of.emplace(key, mine.size()).first;
                      mine.push_back(x);
                    }
                  st.sample.push_back(found->second);
                  st.weight.push_back(wi * wj * wk);
                }
        };
      // per direction: coarse indices of component c and weights
      std::array<std::vector<std::pair<int, double>>, 3> along;
      for (unsigned int e = 0; e < 3; ++e)
        along[e] = {{0, 1.0}};
      if (c != d)
        {
          // tangential: tensor-product quadratic (Lagrange); across the side
          // (half-way between coarse points) two of the three points inside
          // the box, on either side alike
          for (unsigned int e = 0; e < dim; ++e)
            {
              const double x = (q[e] - prm.lower[e]) / H - (e == c ? 0.0 : 0.5);
              const int    i0 = e != d
                                  ? int(std::lround(x))
                                  : int(std::lround(x + 0.5)) - (side % 2 ? 1 : 0);
              const double t  = x - i0;
              if (std::abs(t) < 1e-9)
                along[e] = {{i0, 1.0}};
              else
                along[e] = {{i0 - 1, 0.5 * t * (t - 1)},
                            {i0, 1 - t * t},
                            {i0 + 1, 0.5 * t * (t + 1)}};
            }
          add(along);
          return st;
        }
      // normal: the coarse face's value plus its slopes along the side times
      // the offset, whose mean over the fine faces in the coarse face is zero
      // (its flux kept)
      std::array<int, 3>    J{{0, 0, 0}};
      std::array<double, 3> offset{{0, 0, 0}};
      J[d] = int(std::lround((q[d] - prm.lower[d]) / H));
      for (unsigned int e = 0; e < dim; ++e)
        if (e != d)
          {
            J[e] = std::min(std::max(int(std::floor((q[e] - prm.lower[e]) / H)),
                                     box_begin[e]),
                            box_end[e] - 1);
            offset[e] = q[e] - (prm.lower[e] + (J[e] + 0.5) * H);
          }
      for (unsigned int e = 0; e < dim; ++e)
        along[e] = {{J[e], 1.0}};
      add(along);
      for (unsigned int e = 0; e < dim; ++e)
        {
          if (e == d)
            continue;
          const bool below = coarse.layout().periodic[e] || J[e] > 0;
          const bool above =
            coarse.layout().periodic[e] || J[e] + 1 < coarse.layout().n[e];
          if (!below && !above)
            continue;
          const double slope = offset[e] / ((below && above) ? 2 * H : H);
          auto         terms = along;
          terms[e]           = {{above ? J[e] + 1 : J[e], slope},
                                {below ? J[e] - 1 : J[e], -slope}};
          add(terms);
        }
      return st;
    }

    template <int dim>
    void
    NestedGrids<dim>::setup_planes()
    {
      std::array<SampleIndex, 3>                        sample_of;
      std::array<std::vector<std::array<double, 3>>, 3> mine;
      const Layout                                     &Fl = fine->layout();
      for (unsigned int side = 0; side < 2 * dim; ++side)
        {
          if (!nested[side] && !on_wall[side])
            continue;
          const unsigned int d = side / 2;
          unsigned int       a, b;
          other_directions(d, a, b);
          for (unsigned int c = 0; c < dim; ++c)
            {
              if (!nested[side] && c != d)
                continue;
              plane_slots.push_back({{c, side}});
              std::vector<Stencil> stencils;
              for (const auto &q : fine->boundary_points(c, side))
                stencils.push_back(
                  plane_stencil(c, side, q, sample_of[c], mine[c]));
              // which entries are this rank's faces (for the net flux)
              std::vector<bool> owned;
              if (c == d && !stencils.empty())
                for (int ib = 0; ib < Fl.ext[b]; ++ib)
                  for (int ia = 0; ia < Fl.ext[a]; ++ia)
                    {
                      const int i = Fl.lo[a] + ia, j = Fl.lo[b] + ib;
                      owned.push_back(
                        i >= Fl.begin[a] && i < Fl.end[a] &&
                        (b >= dim || (j >= Fl.begin[b] && j < Fl.end[b])));
                    }
              plane_owned.push_back(std::move(owned));
              plane_stencils.push_back(std::move(stencils));
            }
        }
      route_samples(mine);
      nested_area = 0;
      for (std::size_t s = 0; s < plane_slots.size(); ++s)
        if (nested[plane_slots[s][1]])
          nested_area +=
            std::count(plane_owned[s].begin(), plane_owned[s].end(), true);
      nested_area = dealii::Utilities::MPI::sum(nested_area, comm) *
                    std::pow(fine->cell_size(), dim - 1);
    }

    template <int dim>
    void
    NestedGrids<dim>::route_samples(
      const std::array<std::vector<std::array<double, 3>>, 3> &mine)
    {
      // every rank's samples once (setup only), each rank picks those it
      // owns and tells their ranks which of their samples it computes
      const int n_ranks = dealii::Utilities::MPI::n_mpi_processes(comm);
      sample_route      = SampleRoute();
      sample_route.evaluate.resize(n_ranks);
      sample_route.receive.resize(n_ranks);
      std::vector<bool> talks(n_ranks, false);
      for (unsigned int c = 0; c < dim; ++c)
        {
          n_samples[c]           = mine[c].size();
          const int        count = int(mine[c].size() * 3);
          std::vector<int> counts(n_ranks), displ(n_ranks + 1, 0);
          MPI_Allgather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, comm);
          for (int r = 0; r < n_ranks; ++r)
            displ[r + 1] = displ[r] + counts[r];
          std::vector<std::array<double, 3>> all(displ[n_ranks] / 3);
          MPI_Allgatherv(mine[c].data(),
                         count,
                         MPI_DOUBLE,
                         all.data(),
                         counts.data(),
                         displ.data(),
                         MPI_DOUBLE,
                         comm);
          std::vector<std::vector<int>> owned(n_ranks);
          for (int r = 0; r < n_ranks; ++r)
            for (int q = displ[r] / 3; q < displ[r + 1] / 3; ++q)
              if (coarse.owns_point(all[q]))
                {
                  sample_route.evaluate[r][c].push_back(all[q]);
                  owned[r].push_back(q - displ[r] / 3);
                }
          const auto in = exchange_lists(owned, comm);
          for (int r = 0; r < n_ranks; ++r)
            {
              sample_route.receive[r][c].assign(in[r].begin(), in[r].end());
              talks[r] = talks[r] || !owned[r].empty() || !in[r].empty();
            }
        }
      for (int r = 0; r < n_ranks; ++r)
        if (talks[r])
          sample_route.ranks.push_back(r);
    }

    template <int dim>
    void
    NestedGrids<dim>::sample_planes(
      std::vector<std::vector<double>> &planes) const
    {
      // the owners compute the samples and send them to the ranks that need
      // them
      const int   me    = dealii::Utilities::MPI::this_mpi_process(comm);
      const auto &route = sample_route;
      std::array<std::vector<double>, 3> samples;
      for (unsigned int c = 0; c < dim; ++c)
        samples[c].assign(n_samples[c], 0.0);
      std::vector<std::vector<double>> incoming(route.ranks.size()),
        outgoing(route.ranks.size());
      for (std::size_t q = 0; q < route.ranks.size(); ++q)
        {
          const int   rank = route.ranks[q];
          std::size_t in = 0, out = 0;
          for (unsigned int c = 0; c < dim; ++c)
            {
              in += route.receive[rank][c].size();
              out += route.evaluate[rank][c].size();
            }
          outgoing[q].assign(out, 0.0);
          std::size_t first = 0;
          for (unsigned int c = 0; c < dim; ++c)
            {
              coarse.add_owned_values(int(c),
                                      route.evaluate[rank][c],
                                      outgoing[q].data() + first);
              first += route.evaluate[rank][c].size();
            }
          if (rank != me)
            incoming[q].resize(in);
        }
      exchange_values(route.ranks, me, 71, outgoing, incoming, comm);
      for (std::size_t q = 0; q < route.ranks.size(); ++q)
        {
          const int                  rank = route.ranks[q];
          const std::vector<double> &values =
            rank == me ? outgoing[q] : incoming[q];
          std::size_t m = 0;
          for (unsigned int c = 0; c < dim; ++c)
            for (const auto target : route.receive[rank][c])
              samples[c][target] = values[m++];
        }
      planes.resize(plane_slots.size());
      // the net outflow of the normal values (this rank's faces)
      double     flux = 0;
      const auto area = std::pow(fine->cell_size(), dim - 1);
      for (std::size_t s = 0; s < plane_slots.size(); ++s)
        {
          const unsigned int c    = plane_slots[s][0];
          const double      *mine = samples[c].data();
          planes[s].assign(plane_stencils[s].size(), 0.0);
          for (std::size_t m = 0; m < plane_stencils[s].size(); ++m)
            {
              const Stencil &st = plane_stencils[s][m];
              for (std::size_t k = 0; k < st.sample.size(); ++k)
                planes[s][m] += st.weight[k] * mine[st.sample[k]];
            }
          const double outward = plane_slots[s][1] % 2 ? 1.0 : -1.0;
          for (std::size_t m = 0; m < plane_owned[s].size(); ++m)
            if (plane_owned[s][m])
              flux += outward * planes[s][m] * area;
        }
      // the normal values keep the coarse fluxes, whose net outflow is zero
      // to the coarse solver's tolerance: that rest removed evenly from the
      // nested sides
      flux = dealii::Utilities::MPI::sum(flux, comm);
      for (std::size_t s = 0; s < plane_slots.size(); ++s)
        if (nested[plane_slots[s][1]] &&
            plane_slots[s][0] == plane_slots[s][1] / 2)
          {
            const double outward = plane_slots[s][1] % 2 ? 1.0 : -1.0;
            for (auto &v : planes[s])
              v -= outward * flux / nested_area;
          }
    }

    template <int dim>
    void
    NestedGrids<dim>::restrict_velocity(
      const std::array<std::vector<double>, 3> &from,
      std::array<std::vector<double>, 3>       &to) const
    {
      restrict_to_coarse(from, to, false);
    }

    template <int dim>
    void
    NestedGrids<dim>::restrict_force(
      const std::array<std::vector<double>, 3> &from,
      std::array<std::vector<double>, 3>       &to) const
    {
      for (unsigned int c = 0; c < dim; ++c)
        std::fill(to[c].begin(), to[c].end(), 0.0);
      restrict_to_coarse(from, to, true);
    }

    template <int dim>
    typename NestedGrids<dim>::RestrictionRoute
    NestedGrids<dim>::restriction_route(const unsigned int c,
                                        const bool         force) const
    {
      // velocity (a flux): the coarse faces inside the box, each the mean of
      // the fine faces on it; force (a density): every coarse face of the
      // box, the fine faces weighted by the hat of the coarse spacing along
      // the component
      RestrictionRoute route;
      Index3          &first = route.first, &extent = route.extent;
      first = box_begin;
      for (unsigned int d = 0; d < dim; ++d)
        extent[d] = box_end[d] - box_begin[d];
      if (!spans[c])
        {
          first[c] += force ? 0 : 1;
          extent[c] += force ? 1 : -1;
        }
      route_to_owners(c, route_partial_sums(c, force, route), route);
      const Layout &Cl = coarse.layout();
      Index3        b, e;
      Cl.owned_range(int(c), b, e);
      for (int k = std::max(b[2], first[2]);
           k < std::min(e[2], first[2] + extent[2]);
           ++k)
        for (int j = std::max(b[1], first[1]);
             j < std::min(e[1], first[1] + extent[1]);
             ++j)
          for (int i = std::max(b[0], first[0]);
               i < std::min(e[0], first[0] + extent[0]);
               ++i)
            route.region.push_back(Cl.index(i, j, k));
      return route;
    }

    template <int dim>
    std::array<std::vector<int>, 3>
    NestedGrids<dim>::route_partial_sums(const unsigned int c,
                                         const bool         force,
                                         RestrictionRoute  &route) const
    {
      const Layout &Fl    = fine->layout();
      const int     r     = int(ratio);
      const Index3 &first = route.first, &extent = route.extent;
      Index3        b, e;
      Fl.owned_range(int(c), b, e);
      // per direction: each owned fine index's coarse face (and along c the
      // next one, the hat's other end; -1 outside), the faces touched
      std::array<std::vector<int>, 3> at, up, touched;
      for (unsigned int d = 0; d < 3; ++d)
        {
          auto wrapped = [&](int ci) {
            if (spans[c] && d == c)
              ci = (ci + extent[c]) % extent[c];
            return ci < 0 || ci >= extent[d] ? -1 : ci;
          };
          for (int i = b[d]; i < e[d]; ++i)
            {
              const int ci = box_begin[d] + i / r - first[d];
              const int m  = d < dim ? i % r : 0;
              route.offset[d].push_back(m);
              at[d].push_back(wrapped(ci));
              up[d].push_back(wrapped(d == c ? ci + 1 : ci));
              if (at[d].back() >= 0 && (d != c || force || m == 0))
                touched[d].push_back(at[d].back());
              if (up[d].back() >= 0 && d == c && force && m > 0)
                touched[d].push_back(up[d].back());
            }
          std::sort(touched[d].begin(), touched[d].end());
          touched[d].erase(std::unique(touched[d].begin(), touched[d].end()),
                           touched[d].end());
        }
      // the partial sums: the tensor product of the touched faces
      std::array<std::size_t, 3> stride{{1, 1, 1}};
      for (unsigned int d = 0; d < 3; ++d)
        {
          std::vector<long> place(extent[d], -1);
          for (std::size_t q = 0; q < touched[d].size(); ++q)
            place[touched[d][q]] = long(q * stride[d]);
          for (std::size_t l = 0; l < at[d].size(); ++l)
            {
              route.slot[d].push_back(at[d][l] < 0 ? -1 : place[at[d][l]]);
              route.slot_up[d].push_back(up[d][l] < 0 ? -1 : place[up[d][l]]);
            }
          if (d + 1 < 3)
            stride[d + 1] = stride[d] * touched[d].size();
        }
      route.n_sums = stride[2] * touched[2].size();
      return touched;
    }

    template <int dim>
    void
    NestedGrids<dim>::route_to_owners(
      const unsigned int                     c,
      const std::array<std::vector<int>, 3> &touched,
      RestrictionRoute                      &route) const
    {
      const Layout                    &Cl     = coarse.layout();
      const Index3                    &first  = route.first;
      const std::array<std::size_t, 3> stride = {
        {1, touched[0].size(), touched[0].size() * touched[1].size()}};
      // each rank's share of them: the faces it owns (boxes() is indexed by
      // the rank in comm: the layouts' Cartesian communicators keep the ranks)
      const auto                    boxes   = Cl.boxes();
      const int                     n_ranks = int(boxes.size());
      std::vector<std::vector<int>> triples(n_ranks);
      route.send_from.resize(n_ranks);
      for (int q = 0; q < n_ranks; ++q)
        {
          Index3 qb = boxes[q][0], qe = boxes[q][1];
          if (!Cl.periodic[c] && qe[c] == Cl.n[c])
            qe[c] += 1;
          std::array<std::vector<std::size_t>, 3> mine;
          for (unsigned int d = 0; d < 3; ++d)
            for (std::size_t p = 0; p < touched[d].size(); ++p)
              if (first[d] + touched[d][p] >= qb[d] &&
                  first[d] + touched[d][p] < qe[d])
                mine[d].push_back(p);
          for (const auto k : mine[2])
            for (const auto j : mine[1])
              for (const auto i : mine[0])
                {
                  route.send_from[q].push_back(i + j * stride[1] +
                                               k * stride[2]);
                  triples[q].insert(triples[q].end(),
                                    {first[0] + touched[0][i],
                                     first[1] + touched[1][j],
                                     first[2] + touched[2][k]});
                }
        }
      const auto in = exchange_lists(triples, comm);
      route.add_to.resize(n_ranks);
      for (int q = 0; q < n_ranks; ++q)
        {
          for (std::size_t m = 0; m < in[q].size(); m += 3)
            route.add_to[q].push_back(
              Cl.index(in[q][m], in[q][m + 1], in[q][m + 2]));
          if (!route.send_from[q].empty() || !route.add_to[q].empty())
            route.ranks.push_back(q);
        }
    }

    template <int dim>
    void
    NestedGrids<dim>::setup_restrictions()
    {
      for (unsigned int c = 0; c < dim; ++c)
        for (const bool force : {false, true})
          routes[force][c] = restriction_route(c, force);
    }

    template <int dim>
    void
    NestedGrids<dim>::restrict_to_coarse(
      const std::array<std::vector<double>, 3> &from,
      std::array<std::vector<double>, 3>       &to,
      const bool                                force) const
    {
      // the partial sums of this rank's fine faces (velocity: the mean of the
      // fine faces on a coarse face; force: the hat weights, total kept),
      // added into the owners' coarse faces in rank order
      const Layout &Fl = fine->layout();
      const int     r  = int(ratio);
      const int     me = dealii::Utilities::MPI::this_mpi_process(comm);
      const double  across =
        std::pow(double(r), -(double(dim) - 1)) / (force ? r * r : 1);
      for (unsigned int c = 0; c < dim; ++c)
        {
          const RestrictionRoute &route = routes[force][c];
          std::vector<double>     sums(route.n_sums, 0.0);
          Index3                  b, e;
          Fl.owned_range(int(c), b, e);
          const auto &slot = route.slot, &slot_up = route.slot_up;
          auto        add = [&](const long   sx,
                         const long   sy,
                         const long   sz,
                         const double value) {
            if (sx >= 0 && sy >= 0 && sz >= 0)
              sums[std::size_t(sx + sy + sz)] += value;
          };
          for (int k = b[2]; k < e[2]; ++k)
            for (int j = b[1]; j < e[1]; ++j)
              for (int i = b[0]; i < e[0]; ++i)
                {
                  const Index3 l{{i - b[0], j - b[1], k - b[2]}};
                  const int    m = route.offset[c][l[c]];
                  if (!force && m != 0)
                    continue;
                  const double v = from[c][Fl.index(i, j, k)] * across;
                  // force: the hat (r - m) / r of the fine face's offset m from
                  // coarse face ci
                  add(slot[0][l[0]],
                      slot[1][l[1]],
                      slot[2][l[2]],
                      force ? v * (r - m) : v);
                  if (force && m > 0)
                    add(slot_up[0][l[0]],
                        slot_up[1][l[1]],
                        slot_up[2][l[2]],
                        v * m);
                }
          const std::size_t                n = route.ranks.size();
          std::vector<std::vector<double>> incoming(n), outgoing(n);
          for (std::size_t q = 0; q < n; ++q)
            {
              const int rank = route.ranks[q];
              if (rank == me)
                continue;
              incoming[q].resize(route.add_to[rank].size());
              for (const auto p : route.send_from[rank])
                outgoing[q].push_back(sums[p]);
            }
          exchange_values(route.ranks,
                          me,
                          61 + int(c) + (force ? 3 : 0),
                          outgoing,
                          incoming,
                          comm);
          for (const auto entry : route.region)
            to[c][entry] = 0;
          for (std::size_t q = 0; q < n; ++q)
            {
              const int   rank    = route.ranks[q];
              const auto &targets = route.add_to[rank];
              for (std::size_t m = 0; m < targets.size(); ++m)
                to[c][targets[m]] +=
                  rank == me ? sums[route.send_from[me][m]] : incoming[q][m];
            }
        }
    }

    template <int dim>
    void
    NestedGrids<dim>::record_force_error()
    {
      // the total force on each grid (it must be the same) and the box's sum of
      // |f|
      std::vector<double> sums(3 * dim, 0.0);
      for (unsigned int c = 0; c < dim; ++c)
        for (int grid = 0; grid < 2; ++grid)
          {
            const Layout &L = grid ? fine->layout() : coarse.layout();
            const std::vector<double> &f =
              grid ? fine->body_force()[c] : coarse.body_force()[c];
            const double volume =
              std::pow(grid ? fine->cell_size() : coarse.cell_size(), dim);
            Index3 b, e;
            L.owned_range(int(c), b, e);
            double total = 0, magnitude = 0;
            for (int k = b[2]; k < e[2]; ++k)
              for (int j = b[1]; j < e[1]; ++j)
                {
                  const double *row = f.data() + L.index(b[0], j, k);
                  for (int i = 0; i < e[0] - b[0]; ++i)
                    {
                      total += row[i];
                      magnitude += std::abs(row[i]);
                    }
                }
            sums[3 * c + grid] = total * volume;
            if (grid)
              sums[3 * c + 2] = magnitude * volume;
          }
      MPI_Allreduce(
        MPI_IN_PLACE, sums.data(), int(sums.size()), MPI_DOUBLE, MPI_SUM, comm);
      for (unsigned int c = 0; c < dim; ++c)
        if (sums[3 * c + 2] > 0)
          max_force_error =
            std::max(max_force_error,
                     std::abs(sums[3 * c] - sums[3 * c + 1]) / sums[3 * c + 2]);
    }

    template <int dim>
    void
    NestedGrids<dim>::match_pressure()
    {
      // sums and counts of the coarse and the fine pressure in the coarse
      // cells of the box next to its nested sides
      const int r                 = int(ratio);
      auto      along_nested_side = [&](const Index3 &ci) {
        for (unsigned int d = 0; d < dim; ++d)
          if ((nested[2 * d] && ci[d] == box_begin[d]) ||
              (nested[2 * d + 1] && ci[d] == box_end[d] - 1))
            return true;
        return false;
      };
      double sums[4] = {0, 0, 0, 0};
      Index3 b, e;
      coarse.layout().owned_range(-1, b, e);
      for (int k = std::max(b[2], box_begin[2]); k < std::min(e[2], box_end[2]);
           ++k)
        for (int j = std::max(b[1], box_begin[1]);
             j < std::min(e[1], box_end[1]);
             ++j)
          for (int i = std::max(b[0], box_begin[0]);
               i < std::min(e[0], box_end[0]);
               ++i)
            if (along_nested_side({{i, j, k}}))
              {
                sums[0] += coarse.state().p[coarse.layout().index(i, j, k)];
                sums[1] += 1;
              }
      fine->layout().owned_range(-1, b, e);
      for (int k = b[2]; k < e[2]; ++k)
        for (int j = b[1]; j < e[1]; ++j)
          for (int i = b[0]; i < e[0]; ++i)
            {
              const Index3 ci{{box_begin[0] + i / r,
                               dim > 1 ? box_begin[1] + j / r : 0,
                               dim > 2 ? box_begin[2] + k / r : 0}};
              if (along_nested_side(ci))
                {
                  sums[2] += fine->state().p[fine->layout().index(i, j, k)];
                  sums[3] += 1;
                }
            }
      MPI_Allreduce(MPI_IN_PLACE, sums, 4, MPI_DOUBLE, MPI_SUM, comm);
      fine->shift_pressure(sums[0] / sums[1] - sums[2] / sums[3]);
    }

    template <int dim>
    void
    NestedGrids<dim>::start_run(const bool write_files)
    {
      if (fine && write_files)
        {
          int ok = 1;
          if (dealii::Utilities::MPI::this_mpi_process(comm) == 0)
            {
              std::error_code error;
              std::filesystem::create_directories(prm.output_directory +
                                                    "/level1",
                                                  error);
              ok = error ? 0 : 1;
            }
          require(dealii::Utilities::MPI::min(ok, comm) == 1,
                  "Output directory: cannot create <" + prm.output_directory +
                    "/level1> for the refined box");
        }
      coarse.start_run(write_files);
      if (fine)
        fine->start_run(write_files);
    }

    template <int dim>
    bool
    NestedGrids<dim>::finished() const
    {
      return coarse.finished();
    }

    template <int dim>
    double
    NestedGrids<dim>::next_time_step()
    {
      const double dt = coarse.next_time_step();
      return fine ? std::min(dt, fine->next_time_step()) : dt;
    }

    template <int dim>
    void
    NestedGrids<dim>::advance(const double dt)
    {
      if (!fine)
        return coarse.advance(dt);
      // the box's force on the coarse faces it covers
      double start = MPI_Wtime();
      restrict_force(fine->body_force(), coarse.body_force());
      record_force_error();
      transfer_seconds += MPI_Wtime() - start;
      coarse.advance_state(dt);
      start = MPI_Wtime();
      std::swap(planes_old, planes_new);
      t_old = t_new;
      sample_planes(planes_new);
      t_new = coarse.time();
      transfer_seconds += MPI_Wtime() - start;
      fine->advance_state(dt);
      start = MPI_Wtime();
      restrict_velocity(fine->state().u, coarse.velocity_for_update());
      coarse.velocity_changed(false);
      match_pressure();
      transfer_seconds += MPI_Wtime() - start;
      ++n_advances;
      // the series rows and output of the grids as they now are
      coarse.record_step();
      fine->record_step();
    }

    template <int dim>
    void
    NestedGrids<dim>::finish_run()
    {
      coarse.finish_run();
      if (fine)
        fine->finish_run();
    }

    template <int dim>
    void
    NestedGrids<dim>::fill_summary(Summary &summary) const
    {
      coarse.fill_summary(summary);
      if (!fine)
        return;
      Summary box;
      fine->fill_summary(box);
      summary.add_prefixed(box, "level1_");
      summary.set("refinement_ratio", double(ratio));
      // |total force on the coarse grid - the box's| / the box's sum of |f|,
      // largest over the steps
      summary.set("refinement_force_error_max", max_force_error);
      // the transfers between the grids (restrictions, side samples, the
      // pressure match; the coarse velocity's update included), max over ranks
      summary.set("refinement_transfer_seconds_per_step",
                  n_advances
                    ? dealii::Utilities::MPI::max(transfer_seconds, comm) /
                        n_advances
                    : 0.0);
    }

    template <int dim>
    void
    NestedGrids<dim>::save_state(std::ostream &out) const
    {
      coarse.save_state(out);
      if (!fine)
        return;
      fine->save_state(out);
      binary::write(out, t_old);
      binary::write(out, t_new);
      binary::write(out, max_force_error);
      for (const auto *planes : {&planes_old, &planes_new})
        for (const auto &plane : *planes)
          binary::write(out, plane);
    }

    template <int dim>
    void
    NestedGrids<dim>::load_state(std::istream &in)
    {
      coarse.load_state(in);
      if (!fine)
        return;
      fine->load_state(in);
      binary::read(in, t_old);
      binary::read(in, t_new);
      binary::read(in, max_force_error);
      for (auto *planes : {&planes_old, &planes_new})
        for (auto &plane : *planes)
          binary::read(in, plane, (long long)plane.size());
    }

    template class NestedGrids<2>;
    template class NestedGrids<3>;
  } // namespace fluid
} // namespace ifed
