#include <deal.II/base/point.h>

#include <ifed/base/exceptions.h>
#include <ifed/fluid/navier_stokes.h>

#include <algorithm>

#include "navier_stokes_internal.h"

namespace ifed
{
  namespace fluid
  {
    using namespace internal;

    template <int dim>
    void
    NavierStokes<dim>::boundary_values(const double           time,
                                       std::array<Planes, 3> &velocity) const
    {
      for (unsigned int c = 0; c < dim; ++c)
        for (unsigned int d = 0; d < dim; ++d)
          for (unsigned int hi = 0; hi < 2; ++hi)
            {
              const unsigned int side  = 2 * d + hi;
              auto              &plane = velocity[c][side];
              if (!(hi ? grid.upper_boundary(d) : grid.lower_boundary(d)))
                {
                  plane.clear();
                  continue;
                }
              unsigned int a, b;
              other_directions(d, a, b);
              plane.assign(std::size_t(grid.ext[a]) * grid.ext[b], 0.0);
              if (provided_sides[c][side])
                {
                  plane_provider(time, c, side, plane);
                  continue;
                }
              if (!wall_functions[side])
                continue;
              wall_functions[side]->set_time(time);
              for (int ib = 0; ib < grid.ext[b]; ++ib)
                for (int ia = 0; ia < grid.ext[a]; ++ia)
                  {
                    if (velocity_signs[c].sign(side, ia, ib) > 0)
                      continue; // open: no wall velocity
                    const dealii::Point<dim> pt = plane_point(c, side, ia, ib);
                    // tangential components on an open part are zero: sign
                    // tells
                    if (c != d)
                      {
                        std::array<double, 3> q{{0, 0, 0}};
                        for (unsigned int e = 0; e < dim; ++e)
                          q[e] = pt[e];
                        if (is_open(side, q))
                          continue;
                      }
                    plane[std::size_t(ia) + std::size_t(ib) * grid.ext[a]] =
                      wall_functions[side]->value(pt, c);
                  }
            }
    }

    template <int dim>
    dealii::Point<dim>
    NavierStokes<dim>::plane_point(const unsigned int c,
                                   const unsigned int side,
                                   const int          ia,
                                   const int          ib,
                                   const bool         periodic_images) const
    {
      // on the side; along the others at the component's own positions,
      // ghost positions clamped to the box (or, along a periodic direction,
      // the images beyond it)
      const unsigned int d = side / 2;
      unsigned int       a, b;
      other_directions(d, a, b);
      dealii::Point<dim> pt;
      pt[d] = prm.lower[d] + (side % 2 ? grid.n[d] * h : 0.0);
      for (const unsigned int e : {a, b})
        if (e < dim)
          {
            const double x =
              grid.lo[e] + (e == a ? ia : ib) + ((e == c) ? 0.0 : 0.5);
            pt[e] = prm.lower[e] +
                    (periodic_images && grid.periodic[e]
                       ? x
                       : std::min(std::max(x, 0.0), double(grid.n[e]))) *
                      h;
          }
      return pt;
    }

    template <int dim>
    void
    NavierStokes<dim>::set_boundary_provider(
      const std::array<std::array<bool, 6>, 3> &sides,
      PlaneProvider                             provider)
    {
      for (unsigned int c = 0; c < dim; ++c)
        for (unsigned int s = 0; s < 2 * dim; ++s)
          require(
            !sides[c][s] || prm.side_type[s] == "wall",
            std::string(
              "NavierStokes: provided boundary values need a wall at side ") +
              side_name(s));
      provided_sides = sides;
      plane_provider = std::move(provider);
    }

    template <int dim>
    std::vector<std::array<double, 3>>
    NavierStokes<dim>::boundary_points(const unsigned int c,
                                       const unsigned int side) const
    {
      std::vector<std::array<double, 3>> points;
      const unsigned int                 d = side / 2;
      if (!(side % 2 ? grid.upper_boundary(d) : grid.lower_boundary(d)))
        return points;
      unsigned int a, b;
      other_directions(d, a, b);
      for (int ib = 0; ib < grid.ext[b]; ++ib)
        for (int ia = 0; ia < grid.ext[a]; ++ia)
          {
            const dealii::Point<dim> pt = plane_point(c, side, ia, ib, true);
            std::array<double, 3>    q{{0, 0, 0}};
            for (unsigned int e = 0; e < dim; ++e)
              q[e] = pt[e];
            points.push_back(q);
          }
      return points;
    }

    template <int dim>
    void
    NavierStokes<dim>::add_owned_values(
      const int                                 centring,
      const std::vector<std::array<double, 3>> &points,
      double                                   *values) const
    {
      const std::vector<double> &a = centring < 0 ? x.p : x.u[centring];
      for (std::size_t q = 0; q < points.size(); ++q)
        if (owns_point(points[q]))
          values[q] += interpolate_at(a, centring, points[q]);
    }

    template <int dim>
    void
    NavierStokes<dim>::pressure_planes(const double time, Planes &planes) const
    {
      for (auto &f : region_functions)
        f->set_time(time);
      for (unsigned int d = 0; d < dim; ++d)
        for (unsigned int hi = 0; hi < 2; ++hi)
          {
            const unsigned int side = 2 * d + hi;
            planes[side].clear();
            if (!(hi ? grid.upper_boundary(d) : grid.lower_boundary(d)))
              continue;
            unsigned int a, b;
            other_directions(d, a, b);
            planes[side].assign(std::size_t(grid.ext[a]) * grid.ext[b], 0.0);
            for (int ib = 0; ib < grid.ext[b]; ++ib)
              for (int ia = 0; ia < grid.ext[a]; ++ia)
                {
                  std::array<double, 3> q{{0, 0, 0}};
                  q[d] = prm.lower[d] + (hi ? grid.n[d] * h : 0.0);
                  for (const unsigned int e : {a, b})
                    if (e < dim)
                      {
                        const int i = grid.lo[e] + (e == a ? ia : ib);
                        q[e] = prm.lower[e] + std::min(std::max(i + 0.5, 0.0),
                                                       double(grid.n[e])) *
                                                h;
                      }
                  const int r = region_of(side, q);
                  if (r < 0)
                    continue;
                  double value = region_pressure[r];
                  if (!region_overridden[r])
                    {
                      // the expression at this boundary point
                      dealii::Point<dim> pt;
                      for (unsigned int e = 0; e < dim; ++e)
                        pt[e] = q[e];
                      value = region_functions[r]->value(pt);
                    }
                  planes[side][std::size_t(ia) +
                               std::size_t(ib) * grid.ext[a]] = value;
                }
          }
    }

    template <int dim>
    void
    NavierStokes<dim>::fill_velocity_ghosts(
      std::array<std::vector<double>, 3> &u,
      const std::array<Planes, 3>        *values,
      const int                           width)
    {
      const double t0 = seconds();
      for (unsigned int c = 0; c < dim; ++c)
        grid.exchange(u[c], width);
      times.exchange += seconds() - t0;
      for (unsigned int c = 0; c < dim; ++c)
        velocity_signs[c].fill_ghosts(
          grid, u[c].data(), width, values ? &(*values)[c] : nullptr, true);
    }

    template <int dim>
    void
    NavierStokes<dim>::fill_pressure_ghosts(std::vector<double> &p,
                                            const Planes        *values,
                                            const int            width)
    {
      const double t0 = seconds();
      grid.exchange(p, width);
      times.exchange += seconds() - t0;
      pressure_signs.fill_ghosts(grid, p.data(), width, values, false);
    }

#define IFED_INSTANTIATE(dim)                                                      \
  template void NavierStokes<dim>::boundary_values(                                \
    const double time, std::array<Planes, 3> &velocity) const;                     \
  template dealii::Point<dim> NavierStokes<dim>::plane_point(                      \
    const unsigned int c,                                                          \
    const unsigned int side,                                                       \
    const int          ia,                                                         \
    const int          ib,                                                         \
    const bool         periodic_images) const;                                             \
  template void NavierStokes<dim>::set_boundary_provider(                          \
    const std::array<std::array<bool, 6>, 3> &sides, PlaneProvider provider);      \
  template std::vector<std::array<double, 3>>                                      \
                NavierStokes<dim>::boundary_points(const unsigned int c,           \
                                     const unsigned int side) const; \
  template void NavierStokes<dim>::add_owned_values(                               \
    const int                                 centring,                            \
    const std::vector<std::array<double, 3>> &points,                              \
    double                                   *values) const;                                                         \
  template void NavierStokes<dim>::pressure_planes(const double time,              \
                                                   Planes      &planes) const;          \
  template void NavierStokes<dim>::fill_velocity_ghosts(                           \
    std::array<std::vector<double>, 3> &u,                                         \
    const std::array<Planes, 3>        *values,                                    \
    const int                           width);                                                              \
  template void NavierStokes<dim>::fill_pressure_ghosts(                           \
    std::vector<double> &p, const Planes *values, const int width);

    IFED_INSTANTIATE(2)
    IFED_INSTANTIATE(3)
#undef IFED_INSTANTIATE
  } // namespace fluid
} // namespace ifed
