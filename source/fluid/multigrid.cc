// ifed-heart: geometric multigrid on staggered-grid arrays.
//
// Levels: the fine layout, then boxes coarsened by 2 while the global cell
// counts are even (>= 2 coarse cells) and the local boxes are even; a coarse
// grid of at most `gather_cells` cells (or one whose boxes would be odd or
// thinner than the ghost band) is gathered onto every rank and coarsened
// further there without communication. Smoother: red-black Gauss-Seidel.
// Transfers per direction: cell-centred averaging / linear interpolation
// (3/4, 1/4); node-centred full weighting (1/4, 1/2, 1/4) / linear.
// Coarse operators are rediscretised.
#include <ifed/base/exceptions.h>
#include <ifed/fluid/multigrid.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <type_traits>

namespace ifed
{
  namespace fluid
  {
    BoundarySigns::BoundarySigns(const Layout                &layout,
                                 const int                    centring_,
                                 const std::array<double, 3> &lower,
                                 const double                 h,
                                 const OpenTest              &is_open)
        : centring(centring_)
    {
      for (unsigned int d = 0; d < layout.dim; ++d)
        for (unsigned int hi = 0; hi < 2; ++hi)
          {
            const unsigned int side = 2 * d + hi;
            if (!(hi ? layout.upper_boundary(d) : layout.lower_boundary(d)))
              continue;
            unsigned int a, b;
            other_directions(d, a, b);
            plane_ext[side] = layout.ext[a];
            signs[side].resize(std::size_t(layout.ext[a]) * layout.ext[b]);
            for (int ib = 0; ib < layout.ext[b]; ++ib)
              for (int ia = 0; ia < layout.ext[a]; ++ia)
                {
                  std::array<double, 3> x{{0, 0, 0}};
                  x[d] = lower[d] + (hi ? layout.n[d] * h : 0.0);
                  for (const unsigned int e : {a, b})
                    if (e < layout.dim)
                      {
                        const int    i   = layout.lo[e] + (e == a ? ia : ib);
                        const double off = (int(e) == centring) ? 0.0 : 0.5;
                        x[e] = lower[e] + std::min(std::max(i + off, 0.0),
                                                   double(layout.n[e])) *
                                            h;
                      }
                  const bool  open = is_open(side, x);
                  signed char s;
                  if (centring < 0)
                    s = open ? -1 : 1;
                  else if (centring == int(d))
                    s = open ? 1 : -1;
                  else
                    s = -1;
                  signs[side][std::size_t(ia) +
                              std::size_t(ib) * plane_ext[side]] = s;
                  if (s < 0)
                    all_neumann = false;
                  if (open)
                    any_open = true;
                }
          }
    }

    template <typename Number>
    void
    BoundarySigns::fill_ghosts(const Layout                             &L,
                               Number                                   *x,
                               const int                                 width,
                               const std::array<std::vector<double>, 6> *values,
                               const bool quadratic,
                               const int  only_direction) const
    {
      // Ghosts by reflection with boundary values v (0 without values):
      // fixed node: q0 = v, ghost = 2 v - mirror; open node: mirror;
      // cell-centred: ghost = (s < 0 ? 2 v : 0) + s * interior.
      for (unsigned int d = 0; d < L.dim; ++d)
        for (unsigned int hi = 0; hi < 2; ++hi)
          {
            if (!(hi ? L.upper_boundary(d) : L.lower_boundary(d)) ||
                (only_direction >= 0 && int(d) != only_direction))
              continue;
            const unsigned int side = 2 * d + hi;
            unsigned int       a, b;
            other_directions(d, a, b);
            const std::ptrdiff_t sd   = L.stride[d];
            const bool           node = (centring == int(d));
            const int g = width < 0 ? L.gw[d] : std::min(width, L.gw[d]);
            // the upper node lies in the ghost band: at most gw - 1 layers
            // beyond it
            const int gn = hi ? std::min(g, L.gw[d] - 1) : g;
            for (int ib = 0; ib < L.ext[b]; ++ib)
              for (int ia = 0; ia < L.ext[a]; ++ia)
                {
                  const double s = sign(side, ia, ib);
                  const double v =
                    values
                      ? (*values)[side]
                                 [std::size_t(ia) + std::size_t(ib) * L.ext[a]]
                      : 0.0;
                  const double two_v = s < 0 ? 2 * v : 0.0;
                  Index3       p;
                  p[a] = L.lo[a] + ia;
                  p[b] = L.lo[b] + ib;
                  // base: the boundary node (node) or the first interior cell
                  p[d] = hi ? (node ? L.n[d] : L.n[d] - 1) : 0;
                  Number *const        q   = x + L.index(p[0], p[1], p[2]);
                  const std::ptrdiff_t dir = hi ? sd : -sd;
                  if (node)
                    {
                      if (s < 0)
                        q[0] = Number(v);
                      for (int m = 1; m <= gn; ++m)
                        q[m * dir] = Number(two_v + s * q[-m * dir]);
                    }
                  else
                    {
                      for (int m = 0; m < g; ++m)
                        q[(m + 1) * dir] = Number(two_v + s * q[-m * dir]);
                      // Dirichlet velocity: the first ghost by quadratic
                      // extrapolation through the wall value, so that the
                      // Laplacian is exact for quadratic profiles
                      if (quadratic && s < 0)
                        q[dir] = Number((8.0 * v - 6.0 * q[0] + q[-dir]) / 3.0);
                    }
                }
          }
    }


    Multigrid::Multigrid(const Layout                &fine,
                         const int                    centring_,
                         const std::array<double, 3> &lower_,
                         const double                 h,
                         const OpenTest              &is_open,
                         const MultigridParameters   &parameters)
        : centring(centring_)
        , lower(lower_)
        , prm(parameters)
    {
      require(fine.ghost >= 2, "multigrid needs a ghost width of at least 2");
      levels.emplace_back();
      levels.back().layout = fine;
      levels.back().h      = h;
      while (true)
        {
          const Layout &L   = levels.back().layout;
          bool          can = true;
          for (unsigned int d = 0; d < L.dim; ++d)
            can = can && (L.n[d] % 2 == 0) && (L.n[d] / 2 >= 2);
          if (!can)
            break;
          Level next;
          next.h = 2 * levels.back().h;
          if (L.distributed)
            {
              int even = 1;
              for (unsigned int d = 0; d < L.dim; ++d)
                even = even && L.begin[d] % 2 == 0 && L.end[d] % 2 == 0;
              MPI_Allreduce(MPI_IN_PLACE, &even, 1, MPI_INT, MPI_MIN, L.comm);
              if (!even)
                break;
              Layout      coarse = L.coarsened(2);
              int         ok     = 1;
              std::size_t cells  = 1;
              for (unsigned int d = 0; d < L.dim; ++d)
                {
                  cells *= coarse.n[d];
                  ok = ok && coarse.end[d] - coarse.begin[d] >= 2 &&
                       coarse.begin[d] % 2 == 0 && coarse.end[d] % 2 == 0;
                }
              MPI_Allreduce(MPI_IN_PLACE, &ok, 1, MPI_INT, MPI_MIN, L.comm);
              if (ok && cells > prm.gather_cells)
                next.layout = coarse;
              else
                {
                  Index3 cn = L.n;
                  for (unsigned int d = 0; d < L.dim; ++d)
                    cn[d] /= 2;
                  next.layout = Layout::replicated(L.dim, cn, L.periodic, 2);
                  next.gathered_from_finer = true;
                }
            }
          else
            next.layout = L.coarsened(2);
          levels.push_back(std::move(next));
        }
      for (auto &level : levels)
        {
          level.signs =
            BoundarySigns(level.layout, centring, lower, level.h, is_open);
          // the finest level's x and b are the caller's, unless the
          // cycles run in single precision
          auto allocate = [&](auto &a) {
            if (&level != &levels[0] || prm.single_precision)
              {
                a.x.assign(level.layout.size, 0);
                a.b.assign(level.layout.size, 0);
              }
            a.r.assign(level.layout.size, 0);
          };
          if (prm.single_precision)
            allocate(level.data<float>());
          else
            allocate(level.data<double>());
        }
      // Per level: a small open region may have no open point on a coarse
      // grid, which makes that level's Poisson problem singular.
      for (auto &level : levels)
        {
          int all_neumann = level.signs.all_neumann ? 1 : 0;
          if (level.layout.distributed)
            MPI_Allreduce(MPI_IN_PLACE,
                          &all_neumann,
                          1,
                          MPI_INT,
                          MPI_MIN,
                          level.layout.comm);
          level.signs.all_neumann = all_neumann;
        }
      set_coefficients(0.0, 1.0);
    }

    void
    Multigrid::set_coefficients(const double alpha_, const double beta_)
    {
      alpha       = alpha_;
      beta        = beta_;
      is_singular = (alpha == 0.0) && levels[0].signs.all_neumann;
      // d = alpha h^2 / (2 dim beta) large: the operator is nearly its
      // diagonal and one Gauss-Seidel sweep reduces the error by about
      // 1/(1 + d)^2; the coarse levels would be wasted work
      const double h = levels[0].h;
      dominance =
        beta > 0 ? alpha * h * h / (2.0 * levels[0].layout.dim * beta) : 1e300;
      smoother_only = dominance >= prm.smoother_only_dominance;
      for (auto &level : levels)
        build_fixes(level);
    }

    namespace
    {
      int
      colour_of(const Layout &L, const std::size_t id)
      {
        // recover the global index to know the colour
        const int i = int(id % L.stride[1]) + L.lo[0];
        const int j = int((id / L.stride[1]) % L.ext[1]) + L.lo[1];
        const int k = int(id / L.stride[2]) + L.lo[2];
        return (i + j + k) & 1;
      }
    } // namespace

    Multigrid::BoundaryPoints
    Multigrid::collect_boundary_points(const Level  &level,
                                       const Index3 &b,
                                       const Index3 &e,
                                       const int     skip,
                                       const double  c,
                                       const double  D0) const
    {
      const Layout  &L = level.layout;
      BoundaryPoints special;
      for (unsigned int d = 0; d < L.dim; ++d)
        for (unsigned int hi = 0; hi < 2; ++hi)
          {
            if (!(hi ? L.upper_boundary(d) : L.lower_boundary(d)) ||
                int(d) == skip)
              continue;
            const unsigned int side = 2 * d + hi;
            unsigned int       a, bb;
            other_directions(d, a, bb);
            const bool node = (centring == int(d));
            for (int ib = b[bb]; ib < e[bb]; ++ib)
              for (int ia = b[a]; ia < e[a]; ++ia)
                {
                  const double s =
                    level.signs.sign(side, ia - L.lo[a], ib - L.lo[bb]);
                  Index3 p;
                  p[a]                 = ia;
                  p[bb]                = ib;
                  p[d]                 = hi ? (node ? L.n[d] : L.n[d] - 1) : 0;
                  const std::size_t id = L.index(p[0], p[1], p[2]);
                  auto              it = special.find(id);
                  if (it == special.end())
                    it = special.emplace(id, std::make_pair(D0, false)).first;
                  if (node)
                    {
                      if (s < 0)
                        it->second.second = true;
                    }
                  else
                    it->second.first -= s * c;
                }
          }
      return special;
    }

    void
    Multigrid::build_fixes(Level &level)
    {
      const Layout &L  = level.layout;
      const double  c  = beta / (level.h * level.h);
      const double  D0 = alpha + 2.0 * L.dim * c;
      level.inv_diag   = 1.0 / D0;
      // For the finest level of a gathered hierarchy, only the owned points.
      Index3 b, e;
      L.owned_range(centring, b, e);
      const BoundaryPoints special =
        collect_boundary_points(level, b, e, -1, c, D0);
      level.fixes[0].clear();
      level.fixes[1].clear();
      for (const auto &entry : special)
        {
          const double factor =
            entry.second.second ? 0.0 : D0 / entry.second.first;
          level.fixes[colour_of(L, entry.first)].emplace_back(entry.first,
                                                              factor);
        }

      const unsigned int s = L.dim - 1;
      build_shell_fixes(level, b, e, s, c, D0);
      const std::size_t n_saved = std::max({level.fixes[0].size(),
                                            level.fixes[1].size(),
                                            level.shell_fixes.size()});
      level.data<float>().saved.resize(prm.single_precision ? n_saved : 0);
      level.data<double>().saved.resize(
        n_saved); // (smoother-only cycles are double)

      build_deferred(level, b, e, s);
    }

    void
    Multigrid::build_shell_fixes(Level             &level,
                                 const Index3      &b,
                                 const Index3      &e,
                                 const unsigned int s,
                                 const double       c,
                                 const double       D0) const
    {
      // The ghost planes across the slowest direction with another rank
      // (see Level::shell_lower): their red points and boundary factors.
      const Layout &L          = level.layout;
      auto          other_rank = [&](const int nb) {
        return nb != MPI_PROC_NULL && nb != L.rank;
      };
      const bool shell_ok = prm.fused_smoothing && prm.overlap_exchange &&
                            L.distributed && L.gw[s] >= 2;
      level.shell_lower = shell_ok && other_rank(L.neighbours[s][0]);
      level.shell_upper = shell_ok && other_rank(L.neighbours[s][1]);
      level.shell_fixes.clear();
      for (const int q : {level.shell_lower ? b[s] - 1 : -1000000,
                          level.shell_upper ? e[s] : -1000000})
        {
          if (q == -1000000)
            continue;
          Index3 sb = b, se = e;
          sb[s] = q;
          se[s] = q + 1;
          const BoundaryPoints shell =
            collect_boundary_points(level, sb, se, int(s), c, D0);
          for (const auto &entry : shell)
            if (colour_of(L, entry.first) == 0)
              level.shell_fixes.emplace_back(entry.first,
                                             entry.second.second
                                               ? 0.0
                                               : D0 / entry.second.first);
        }
      std::sort(level.shell_fixes.begin(), level.shell_fixes.end());
    }

    void
    Multigrid::build_deferred(Level             &level,
                              const Index3      &b,
                              const Index3      &e,
                              const unsigned int s) const
    {
      // Black points next to a side whose ghosts hold red values (see
      // smooth()), with their boundary factor if they have one: sides filled
      // by an exchange, and the sides normal to the centring direction,
      // where the ghost beyond a boundary node mirrors the point on the
      // other side of the node (of the other colour; open boundaries).
      const Layout &L = level.layout;
      level.deferred.clear();
      for (unsigned int d = 0; d < 3; ++d)
        {
          level.exchanged_lower[d] =
            d < L.dim && (!L.lower_boundary(d) || int(d) == centring);
          level.exchanged_upper[d] =
            d < L.dim && (!L.upper_boundary(d) || int(d) == centring);
          // a side with a ghost plane of updated red points waits for nothing
          level.defer_lower[d] =
            level.exchanged_lower[d] && !(d == s && level.shell_lower);
          level.defer_upper[d] =
            level.exchanged_upper[d] && !(d == s && level.shell_upper);
        }
      const auto &ex_lo = level.defer_lower, &ex_hi = level.defer_upper;
      const auto &black = level.fixes[1];
      for (int k = b[2]; k < e[2]; ++k)
        for (int j = b[1]; j < e[1]; ++j)
          {
            const bool whole =
              (ex_lo[1] && j == b[1]) || (ex_hi[1] && j == e[1] - 1) ||
              (ex_lo[2] && k == b[2]) || (ex_hi[2] && k == e[2] - 1);
            for (int i = b[0] + (((b[0] + j + k + 1) & 1) ? 1 : 0); i < e[0];
                 i += 2)
              if (whole || (ex_lo[0] && i == b[0]) ||
                  (ex_hi[0] && i == e[0] - 1))
                {
                  Level::Deferred p;
                  p.index = L.index(i, j, k);
                  const auto it =
                    std::lower_bound(black.begin(),
                                     black.end(),
                                     std::make_pair(p.index, -1e300));
                  p.fixed  = it != black.end() && it->first == p.index;
                  p.factor = p.fixed ? it->second : 1.0;
                  level.deferred.push_back(p);
                }
          }
    }

    template <typename Number>
    void
    Multigrid::fill_ghosts(Level &level, Number *x) const
    {
      // the stencils and transfers reach one layer
      level.layout.exchange(x, 1);
      level.signs.fill_ghosts(level.layout, x, 1);
    }

    template <typename Number>
    void
    Multigrid::residual(Level &level, const Number *b, Number *x, Number *r)
    {
      const Layout &L         = level.layout;
      const double  c_double  = beta / (level.h * level.h);
      const Number  c         = Number(c_double),
                   D0         = Number(alpha + 2.0 * L.dim * c_double);
      const std::ptrdiff_t sy = L.stride[1], sz = L.dim == 3 ? L.stride[2] : 0;
      Index3               lb, le;
      L.owned_range(centring, lb, le);
      // planes of the slowest direction s: the inner ones while the ghost
      // planes from the neighbouring rank are in flight, then the two others
      const unsigned int s      = L.dim - 1;
      const int          planes = le[s] - lb[s];
      auto       fill_signs     = [&]() { level.signs.fill_ghosts(L, x, 1); };
      const bool pending        = prm.overlap_exchange && L.distributed &&
                           planes >= 3 && L.start_exchange(x, 1, fill_signs);
      if (!pending && !(prm.overlap_exchange && L.distributed && planes >= 3))
        fill_ghosts(level, x);
      auto plane_rows = [&](const int q0, const int q1) {
        Index3 b0 = lb, e0 = le;
        b0[s] = q0;
        e0[s] = q1;
        residual_rows(L, b, x, r, b0, e0, c, D0, sy, sz);
      };
      if (pending)
        {
          plane_rows(lb[s] + 1, le[s] - 1);
          L.finish_exchange(x);
          level.signs.fill_ghosts(L, x, 1);
          plane_rows(lb[s], lb[s] + 1);
          plane_rows(le[s] - 1, le[s]);
        }
      else
        plane_rows(lb[s], le[s]);
      for (unsigned int colour = 0; colour < 2; ++colour)
        for (const auto &f : level.fixes[colour])
          if (f.second == 0.0)
            r[f.first] = 0;
    }

    template <typename Number>
    void
    Multigrid::residual_rows(const Layout        &L,
                             const Number        *b,
                             const Number        *x,
                             Number              *r,
                             const Index3        &lb,
                             const Index3        &le,
                             const Number         c,
                             const Number         D0,
                             const std::ptrdiff_t sy,
                             const std::ptrdiff_t sz)
    {
      for (int k = lb[2]; k < le[2]; ++k)
        for (int j = lb[1]; j < le[1]; ++j)
          {
            const std::size_t i0  = L.index(lb[0], j, k);
            const int         len = le[0] - lb[0];
            const Number     *xp  = x + i0;
            if (sz == 0)
              for (int i = 0; i < len; ++i)
                r[i0 + i] =
                  b[i0 + i] - D0 * xp[i] +
                  c * (xp[i - 1] + xp[i + 1] + xp[i - sy] + xp[i + sy]);
            else
              for (int i = 0; i < len; ++i)
                r[i0 + i] = b[i0 + i] - D0 * xp[i] +
                            c * (xp[i - 1] + xp[i + 1] + xp[i - sy] +
                                 xp[i + sy] + xp[i - sz] + xp[i + sz]);
          }
    }

    void
    Multigrid::apply(double *x, double *y)
    {
      Level              &L0 = levels[0];
      std::vector<double> zero(L0.layout.size, 0.0);
      residual<double>(L0, zero.data(), x, y);
      for (std::size_t i = 0; i < L0.layout.size; ++i)
        y[i] = -y[i];
    }

    template <typename Number>
    void
    Multigrid::smooth_two_pass(Level             &level,
                               const Number      *b,
                               Number            *x,
                               const unsigned int sweeps)
    {
      // The reference: a red pass, then a black pass (MultigridParameters::
      // fused_smoothing = false; tests/unit/multigrid_fused_smoother).
      const Layout        &L     = level.layout;
      const Number         c     = Number(beta / (level.h * level.h));
      const Number         Dinv  = Number(level.inv_diag);
      auto                &saved = level.data<Number>().saved;
      const std::ptrdiff_t sy = L.stride[1], sz = L.dim == 3 ? L.stride[2] : 0;
      Index3               lb, le;
      L.owned_range(centring, lb, le);
      for (unsigned int s = 0; s < sweeps; ++s)
        for (int colour = 0; colour < 2; ++colour)
          {
            fill_ghosts(level, x);
            auto &fixes = level.fixes[colour];
            for (std::size_t m = 0; m < fixes.size(); ++m)
              saved[m] = x[fixes[m].first];
            for (int k = lb[2]; k < le[2]; ++k)
              for (int j = lb[1]; j < le[1]; ++j)
                {
                  const int first =
                    lb[0] + (((lb[0] + j + k + colour) & 1) ? 1 : 0);
                  // xr[m], br[m]: the point (first + m, j, k)
                  const std::size_t row = L.index(first, j, k);
                  Number           *xr  = x + row;
                  const Number     *br  = b + row;
                  const int         len = le[0] - first;
                  if (sz == 0)
                    for (int m = 0; m < len; m += 2)
                      xr[m] = (br[m] + c * (xr[m - 1] + xr[m + 1] + xr[m - sy] +
                                            xr[m + sy])) *
                              Dinv;
                  else
                    for (int m = 0; m < len; m += 2)
                      xr[m] =
                        (br[m] + c * (xr[m - 1] + xr[m + 1] + xr[m - sy] +
                                      xr[m + sy] + xr[m - sz] + xr[m + sz])) *
                        Dinv;
                }
            for (std::size_t m = 0; m < fixes.size(); ++m)
              {
                Number &v = x[fixes[m].first];
                v         = Number(saved[m] + (v - saved[m]) * fixes[m].second);
              }
          }
    }

    template <typename Number>
    void
    Multigrid::smooth(Level             &level,
                      const Number      *b,
                      Number            *x,
                      const unsigned int sweeps,
                      const bool         zero_start)
    {
      // Red-black Gauss-Seidel, both colours in one pass over the arrays:
      // row r of red, then row r - lag of black, where lag is one row (2D)
      // or one plane (3D), so that every black point sees its red
      // neighbours updated and every red point its black neighbours not yet
      // updated: the same arithmetic as a red pass followed by a black pass,
      // with x and b read once per sweep instead of twice. Black points next
      // to a side whose ghosts hold red values (an exchange with another
      // rank or a periodic copy; the mirror beyond a boundary node) wait
      // until the ghosts are filled again after the pass.
      if (!prm.fused_smoothing)
        {
          smooth_two_pass(level, b, x, sweeps);
          return;
        }
      const Layout        &L     = level.layout;
      const Number         c     = Number(beta / (level.h * level.h));
      const Number         Dinv  = Number(level.inv_diag);
      auto                &saved = level.data<Number>().saved;
      const std::ptrdiff_t sy = L.stride[1], sz = L.dim == 3 ? L.stride[2] : 0;
      Index3               lb, le;
      L.owned_range(centring, lb, le);
      const int   ny = le[1] - lb[1], rows = ny * (le[2] - lb[2]);
      const int   lag   = L.dim == 3 ? ny : 1;
      const auto &ex_lo = level.defer_lower, &ex_hi = level.defer_upper;

      // One row (j, k) of one colour; the boundary factors of the row's
      // points come from `fixes` (sorted by index), starting at `cursor`.
      auto update_row =
        [&](const int                                          colour,
            const int                                          j,
            const int                                          k,
            const std::vector<std::pair<std::size_t, double>> &fixes,
            std::size_t                                       &cursor) {
          const std::size_t row_end = L.index(le[0], j, k);
          std::size_t       q       = cursor;
          for (; q < fixes.size() && fixes[q].first < row_end; ++q)
            saved[q] = x[fixes[q].first];
          const bool defer = colour == 1;
          if (!(defer &&
                ((ex_lo[1] && j == lb[1]) || (ex_hi[1] && j == le[1] - 1) ||
                 (ex_lo[2] && k == lb[2]) || (ex_hi[2] && k == le[2] - 1))))
            {
              int first = lb[0] + (((lb[0] + j + k + colour) & 1) ? 1 : 0);
              int last  = le[0]; // exclusive
              if (defer && ex_lo[0] && first == lb[0])
                first += 2;
              if (defer && ex_hi[0] && (le[0] - 1 - first) % 2 == 0)
                last = le[0] - 1;
              // xr[m], br[m]: the point (first + m, j, k)
              const std::size_t row = L.index(first, j, k);
              Number           *xr  = x + row;
              const Number     *br  = b + row;
              const int         len = last - first;
              if (sz == 0)
                for (int m = 0; m < len; m += 2)
                  xr[m] = (br[m] + c * (xr[m - 1] + xr[m + 1] + xr[m - sy] +
                                        xr[m + sy])) *
                          Dinv;
              else
                for (int m = 0; m < len; m += 2)
                  xr[m] = (br[m] + c * (xr[m - 1] + xr[m + 1] + xr[m - sy] +
                                        xr[m + sy] + xr[m - sz] + xr[m + sz])) *
                          Dinv;
            }
          // points not updated here (deferred) keep saved + 0 * factor = saved
          for (std::size_t m = cursor; m < q; ++m)
            {
              Number &v = x[fixes[m].first];
              v         = Number(saved[m] + (v - saved[m]) * fixes[m].second);
            }
          cursor = q;
        };
      auto row_of = [&](const int r, int &j, int &k) {
        j = lb[1] + r % ny;
        k = lb[2] + r / ny;
      };

      if (level.shell_lower || level.shell_upper)
        smooth_with_shell(level, b, x, sweeps, zero_start, update_row);
      else
        for (unsigned int s = 0; s < sweeps; ++s)
          {
            if (!(s == 0 &&
                  zero_start)) // zeros everywhere: the ghosts are zero too
              fill_ghosts(level, x);
            std::size_t cursor[2] = {0, 0};
            for (int r = 0; r < rows + lag; ++r)
              {
                int j, k;
                if (r < rows)
                  {
                    row_of(r, j, k);
                    update_row(0, j, k, level.fixes[0], cursor[0]);
                  }
                if (r >= lag)
                  {
                    row_of(r - lag, j, k);
                    update_row(1, j, k, level.fixes[1], cursor[1]);
                  }
              }
            update_deferred(level, b, x, false);
          }
    }

    template <typename Number>
    void
    Multigrid::update_deferred(Level        &level,
                               const Number *b,
                               Number       *x,
                               const bool    local_fill) const
    {
      if (level.deferred.empty())
        return;
      const Layout        &L    = level.layout;
      const Number         c    = Number(beta / (level.h * level.h));
      const Number         Dinv = Number(level.inv_diag);
      const std::ptrdiff_t sy = L.stride[1], sz = L.dim == 3 ? L.stride[2] : 0;
      if (local_fill)
        {
          // the slowest direction's ghost planes are up to date
          for (unsigned int d = 0; d + 1 < L.dim; ++d)
            L.exchange_along(x, d, 1);
          level.signs.fill_ghosts(L, x, 1);
        }
      else
        fill_ghosts(level, x);
      for (const auto &d : level.deferred)
        {
          const Number *xr = x + d.index;
          const Number  v =
            sz == 0
               ? (b[d.index] + c * (xr[-1] + xr[1] + xr[-sy] + xr[sy])) * Dinv
               : (b[d.index] +
                 c * (xr[-1] + xr[1] + xr[-sy] + xr[sy] + xr[-sz] + xr[sz])) *
                  Dinv;
          const Number old = x[d.index];
          x[d.index]       = d.fixed ? Number(old + (v - old) * d.factor) : v;
        }
    }

    template <typename Number, typename UpdateRow>
    void
    Multigrid::smooth_with_shell(Level             &level,
                                 const Number      *b,
                                 Number            *x,
                                 const unsigned int sweeps,
                                 const bool         zero_start,
                                 const UpdateRow   &update_row)
    {
      // The slowest direction s has another rank on one side or both. A
      // sweep exchanges two ghost planes there and updates the red points of
      // the first one too (exactly as their owner does: same values, same
      // boundary factors), so black points next to those sides need no
      // second exchange. Planes q of s, owned q0 .. q1-1: red planes
      // q0-1 .. q1 (the ghost ones where there is a rank), black q0 .. q1-1;
      // each black plane after the red planes on both sides of it, each red
      // plane before the black planes on both sides. While the ghost planes
      // are in flight: red q0+1 .. q1-2 and black q0+2 .. q1-3.
      const Layout      &L = level.layout;
      const unsigned int s = L.dim - 1;
      Index3             lb, le;
      L.owned_range(centring, lb, le);
      const int q0 = lb[s], q1 = le[s];
      auto      plane = [&](const int colour, const int q) {
        const bool  ghost = q < q0 || q >= q1;
        const auto &fixes = ghost ? level.shell_fixes : level.fixes[colour];
        const int j0 = L.dim == 3 ? lb[1] : q, j1 = L.dim == 3 ? le[1] : q + 1;
        const int k        = L.dim == 3 ? q : lb[2];
        std::size_t cursor = std::size_t(
          std::lower_bound(fixes.begin(),
                           fixes.end(),
                           std::make_pair(L.index(lb[0], j0, k), -1e300)) -
          fixes.begin());
        for (int j = j0; j < j1; ++j)
          update_row(colour, j, k, fixes, cursor);
      };
      const bool overlap    = q1 - q0 >= 4;
      auto       fill_signs = [&]() { level.signs.fill_ghosts(L, x, 1); };
      for (unsigned int sweep = 0; sweep < sweeps; ++sweep)
        {
          // x = 0 everywhere (the first sweep of a V-cycle): no exchange
          const bool first_of_zero = sweep == 0 && zero_start;
          const bool pending =
            !first_of_zero && L.start_exchange(x, 1, fill_signs, 2);
          if (overlap && !first_of_zero)
            {
              for (int q = q0 + 1; q <= q1 - 2; ++q)
                {
                  L.progress_exchange();
                  plane(0, q);
                  if (q - 1 >= q0 + 2)
                    plane(1, q - 1);
                }
              if (pending)
                L.finish_exchange(x);
              level.signs.fill_ghosts(L, x, 1);
              if (level.shell_lower)
                plane(0, q0 - 1);
              plane(0, q0);
              plane(0, q1 - 1);
              if (level.shell_upper)
                plane(0, q1);
              for (const int q : {q0, q0 + 1, q1 - 2, q1 - 1})
                plane(1, q);
            }
          else
            {
              if (pending)
                L.finish_exchange(x);
              if (!first_of_zero)
                level.signs.fill_ghosts(L, x, 1);
              const int qa = level.shell_lower ? q0 - 1 : q0,
                        qb = level.shell_upper ? q1 : q1 - 1;
              for (int q = qa; q <= qb; ++q)
                {
                  plane(0, q);
                  if (q - 1 >= q0)
                    plane(1, q - 1);
                }
              if (qb == q1 - 1)
                plane(1, q1 - 1);
            }
          update_deferred(level, b, x, true);
        }
    }

    template <typename Number>
    void
    Multigrid::prepare_rhs(Level &level, const Number *b) const
    {
      // b's ghost entries hold no data: the smoother's ghost-plane updates
      // read b there, so they are filled from the owner
      if (level.shell_lower || level.shell_upper)
        level.layout.exchange_along(const_cast<Number *>(b),
                                    level.layout.dim - 1,
                                    1);
    }

    template <typename Number>
    void
    Multigrid::transfer_rows(const std::array<Transfer1D, 3> &t,
                             const Layout                    &S,
                             const Number                    *source,
                             const Layout                    &T,
                             Number                          *target,
                             const bool                       add)
    {
      // target(p) (+)= sum over a, b, c of w0[a] w1[b] w2[c] source(i0[a],
      // i1[b], i2[c]) for the target points p = (P0, P1, P2) of the tables: per
      // target row, first the source line combined over the rows b, c, then the
      // row.
      const auto &t0 = t[0];
      int         lo = std::numeric_limits<int>::max(),
          hi         = std::numeric_limits<int>::min();
      for (const int i : t0.indices)
        {
          lo = std::min(lo, i);
          hi = std::max(hi, i);
        }
      line.assign(std::size_t(hi - lo + 1), 0.0);
      const int n0 = t0.size(), n1 = t[1].size(), n2 = t[2].size();
      // The row stencil as K (<= 3) terms per target point, padded with
      // zero weights: straight-line loops instead of a loop over each
      // point's entries (the same sums: adding 0 * finite changes nothing).
      unsigned int K = 0;
      for (int a = 0; a < n0; ++a)
        K = std::max(K, t0.offset[a + 1] - t0.offset[a]);
      const bool fixed_terms = K >= 1 && K <= 3;
      if (fixed_terms)
        {
          for (unsigned int q = 0; q < K; ++q)
            {
              term_index[q].assign(std::size_t(n0), 0);
              term_weight[q].assign(std::size_t(n0), 0.0);
            }
          for (int a = 0; a < n0; ++a)
            for (unsigned int q = 0; q < K; ++q)
              {
                const unsigned int ia = t0.offset[a] + q;
                const bool         in = ia < t0.offset[a + 1];
                term_index[q][a] =
                  (in ? t0.indices[ia] : t0.indices[t0.offset[a]]) - lo;
                term_weight[q][a] = in ? t0.weights[ia] : 0.0;
              }
        }
      for (int c = 0; c < n2; ++c)
        for (int b = 0; b < n1; ++b)
          {
            std::fill(line.begin(), line.end(), 0.0);
            for (unsigned int kc = t[2].offset[c]; kc < t[2].offset[c + 1];
                 ++kc)
              for (unsigned int jb = t[1].offset[b]; jb < t[1].offset[b + 1];
                   ++jb)
                {
                  const double  w = t[1].weights[jb] * t[2].weights[kc];
                  const Number *src =
                    source + S.index(lo, t[1].indices[jb], t[2].indices[kc]);
                  for (int m = 0; m <= hi - lo; ++m)
                    line[m] += w * src[m];
                }
            Number *dst =
              target + T.index(t0.begin, t[1].begin + b, t[2].begin + c);
            if (fixed_terms)
              {
                const double *l  = line.data();
                const int    *i0 = term_index[0].data(),
                          *i1    = term_index[K > 1 ? 1 : 0].data(),
                          *i2    = term_index[K > 2 ? 2 : 0].data();
                const double *w0 = term_weight[0].data(),
                             *w1 = term_weight[K > 1 ? 1 : 0].data(),
                             *w2 = term_weight[K > 2 ? 2 : 0].data();
                if (K == 1)
                  for (int a = 0; a < n0; ++a)
                    {
                      const double s = w0[a] * l[i0[a]];
                      dst[a]         = Number(add ? dst[a] + s : s);
                    }
                else if (K == 2)
                  for (int a = 0; a < n0; ++a)
                    {
                      const double s = w0[a] * l[i0[a]] + w1[a] * l[i1[a]];
                      dst[a]         = Number(add ? dst[a] + s : s);
                    }
                else
                  for (int a = 0; a < n0; ++a)
                    {
                      const double s =
                        w0[a] * l[i0[a]] + w1[a] * l[i1[a]] + w2[a] * l[i2[a]];
                      dst[a] = Number(add ? dst[a] + s : s);
                    }
                continue;
              }
            for (int a = 0; a < n0; ++a)
              {
                double s = 0;
                for (unsigned int ia = t0.offset[a]; ia < t0.offset[a + 1];
                     ++ia)
                  s += t0.weights[ia] * line[t0.indices[ia] - lo];
                dst[a] = Number(add ? dst[a] + s : s);
              }
          }
    }

    template <typename Number>
    void
    Multigrid::restrict_to(const Level  &fine,
                           const Number *r,
                           Level        &coarse,
                           Number       *bc)
    {
      const Layout &F = fine.layout, &C = coarse.layout;
      Index3        cb, ce;
      if (coarse.gathered_from_finer)
        {
          std::fill(bc, bc + C.size, Number(0));
          Index3 fb, fe;
          F.owned_range(-1, fb, fe);
          for (unsigned int d = 0; d < 3; ++d)
            {
              cb[d] = d < F.dim ? fb[d] / 2 : 0;
              ce[d] = d < F.dim ? fe[d] / 2 : 1;
            }
          if (centring >= 0 && F.upper_boundary(centring))
            ce[centring] += 1;
        }
      else
        C.owned_range(centring, cb, ce);

      // Per direction and coarse index: the fine indices and weights (full
      // weighting: 1/4, 1/2, 1/4 along the centring direction, 1/2, 1/2
      // across it). Each coarse row is one pass over a line of fine values
      // that already combines the fine rows in the other two directions.
      std::array<Transfer1D, 3> t;
      for (unsigned int d = 0; d < 3; ++d)
        {
          auto &td = t[d];
          td.reset(cb[d]);
          for (int I = cb[d]; I < ce[d]; ++I)
            {
              const int c2 = 2 * I;
              if (d >= F.dim)
                td.push({I}, {1.0});
              else if (int(d) == centring)
                td.push({c2 - 1, c2, c2 + 1}, {0.25, 0.5, 0.25});
              else
                td.push({c2, c2 + 1}, {0.5, 0.5});
            }
        }
      transfer_rows(t, F, r, C, bc, false);
      if (coarse.gathered_from_finer)
        MPI_Allreduce(
          MPI_IN_PLACE, bc, int(C.size), mpi_datatype(bc), MPI_SUM, F.comm);
      // fixed (Dirichlet) coarse nodes carry no equation
      for (unsigned int colour = 0; colour < 2; ++colour)
        for (const auto &f : coarse.fixes[colour])
          if (f.second == 0.0)
            bc[f.first] = 0;
    }

    template <typename Number>
    void
    Multigrid::prolongate_add(const Level &coarse,
                              Number      *xc,
                              const Level &fine,
                              Number      *x)
    {
      const Layout &F = fine.layout, &C = coarse.layout;
      Index3        lb, le;
      F.owned_range(centring, lb, le);
      // Per direction and fine index: the coarse indices and weights (linear
      // along the centring direction, 3/4 and 1/4 across it).
      std::array<Transfer1D, 3> t;
      for (unsigned int d = 0; d < 3; ++d)
        {
          auto &td = t[d];
          td.reset(lb[d]);
          for (int v = lb[d]; v < le[d]; ++v)
            {
              if (d >= F.dim)
                td.push({v}, {1.0});
              else if (int(d) == centring)
                {
                  if (v % 2 == 0)
                    td.push({v / 2}, {1.0});
                  else
                    td.push({(v - 1) / 2, (v + 1) / 2}, {0.5, 0.5});
                }
              else
                td.push({v / 2, (v % 2 == 0) ? v / 2 - 1 : v / 2 + 1},
                        {0.75, 0.25});
            }
        }
      transfer_rows(t, C, xc, F, x, true);
      for (unsigned int colour = 0; colour < 2; ++colour)
        for (const auto &f : fine.fixes[colour])
          if (f.second == 0.0)
            x[f.first] = 0;
    }

    void
    Multigrid::zero_fixed(double *x) const
    {
      for (unsigned int colour = 0; colour < 2; ++colour)
        for (const auto &f : levels[0].fixes[colour])
          if (f.second == 0.0)
            x[f.first] = 0.0;
    }

    void
    Multigrid::remove_mean(const Layout &L, double *x) const
    {
      remove_mean_in(L, x);
    }

    template <typename Number>
    void
    Multigrid::remove_mean_in(const Layout &L, Number *x) const
    {
      Index3 b, e;
      L.owned_range(centring, b, e);
      double    s   = 0;
      const int len = e[0] - b[0];
      for (int k = b[2]; k < e[2]; ++k)
        for (int j = b[1]; j < e[1]; ++j)
          {
            const Number *row = x + L.index(b[0], j, k);
            for (int i = 0; i < len; ++i)
              s += row[i];
          }
      if (L.distributed)
        MPI_Allreduce(MPI_IN_PLACE, &s, 1, MPI_DOUBLE, MPI_SUM, L.comm);
      double count = double(L.n[0]) * L.n[1] * L.n[2]; // periodic: n faces too
      const double mean = s / count;
      for (int k = b[2]; k < e[2]; ++k)
        for (int j = b[1]; j < e[1]; ++j)
          {
            Number      *row = x + L.index(b[0], j, k);
            const Number m   = Number(mean);
            for (int i = 0; i < len; ++i)
              row[i] -= m;
          }
    }

    template <typename Number>
    void
    Multigrid::cycle(const unsigned int l, const Number *b, Number *x)
    {
      Level &L = levels[l];
      auto  &r = L.data<Number>().r;
      prepare_rhs(L, b);
      if (l + 1 == levels.size())
        {
          // coarsest: sweeps until the residual has dropped by 1e-10 (in
          // single precision by 1e-5, above its round-off floor: unit
          // round-off 6e-8 times the condition of this small operator)
          const double stop = std::is_same<Number, float>::value ? 1e-5 : 1e-10;
          residual(L, b, x, r.data());
          const double r0 =
            std::sqrt(L.layout.dot(centring, r.data(), r.data()));
          const bool singular = alpha == 0.0 && L.signs.all_neumann;
          for (unsigned int s = 0; s < prm.coarse_sweeps; s += 10)
            {
              smooth(L, b, x, 10);
              if (singular)
                remove_mean_in(L.layout, x);
              residual(L, b, x, r.data());
              if (std::sqrt(L.layout.dot(centring, r.data(), r.data())) <=
                  stop * r0)
                break;
            }
          return;
        }
      smooth(L, b, x, prm.pre_smoothing, true);
      residual(L, b, x, r.data());
      // The restriction reads owned points and, for a face-centred array,
      // the neighbours along the centring direction: only those ghosts.
      if (centring >= 0)
        {
          L.layout.exchange_along(r.data(), unsigned(centring), 1);
          L.signs.fill_ghosts(L.layout, r.data(), 1, nullptr, false, centring);
        }
      Level &C  = levels[l + 1];
      auto  &cd = C.data<Number>();
      restrict_to(L, r.data(), C, cd.b.data());
      if (alpha == 0.0 && C.signs.all_neumann)
        remove_mean_in(C.layout, cd.b.data());
      std::fill(cd.x.begin(), cd.x.end(), Number(0));
      cycle(l + 1, cd.b.data(), cd.x.data());
      fill_ghosts(C, cd.x.data());
      prolongate_add(C, cd.x.data(), L, x);
      smooth(L, b, x, prm.post_smoothing);
    }

    template <typename Number>
    void
    Multigrid::vcycle_in(const Number *b, Number *x)
    {
      std::fill(x, x + levels[0].layout.size, Number(0));
      if (smoother_only)
        {
          prepare_rhs(levels[0], b);
          smooth(levels[0], b, x, prm.pre_smoothing, true);
          return;
        }
      cycle(0, b, x);
      if (is_singular)
        remove_mean_in(levels[0].layout, x);
    }

    void
    Multigrid::vcycle(const double *b, double *x)
    {
      ++n_vcycles;
      // Only fine-level sweeps (smoother_only): double, where rounding b and
      // x would cost more traffic than the float sweeps save.
      if (!prm.single_precision || smoother_only)
        {
          vcycle_in(b, x);
          return;
        }
      // b rounded to float (ghosts too: they are overwritten where read),
      // the cycle in float, x back in double
      auto             &f = levels[0].data<float>();
      const std::size_t n = levels[0].layout.size;
      for (std::size_t m = 0; m < n; ++m)
        f.b[m] = float(b[m]);
      vcycle_in(f.b.data(), f.x.data());
      for (std::size_t m = 0; m < n; ++m)
        x[m] = f.x[m];
    }

    std::vector<double>
    deterministic_rhs(const Multigrid &mg, const Layout &L, const int centring)
    {
      std::vector<double> b(L.size, 0.0);
      Index3              lb, le;
      L.owned_range(centring, lb, le);
      for (int k = lb[2]; k < le[2]; ++k)
        for (int j = lb[1]; j < le[1]; ++j)
          for (int i = lb[0]; i < le[0]; ++i)
            {
              const double v = std::sin(12.9898 * i + 78.233 * j + 37.719 * k);
              b[L.index(i, j, k)] = v - std::floor(v);
            }
      if (mg.singular())
        mg.remove_mean(L, b.data());
      mg.zero_fixed(b.data()); // fixed boundary faces carry no equation
      return b;
    }

    double
    measure_vcycle_factor(Multigrid         &mg,
                          const Layout      &L,
                          const int          centring,
                          const unsigned int max_cycles)
    {
      const std::vector<double> b = deterministic_rhs(mg, L, centring);
      std::vector<double> x(L.size, 0.0), r(L.size), e(L.size), Ax(L.size);
      double              r0 = 0, factor = 0;
      for (unsigned int it = 0; it <= max_cycles; ++it)
        {
          mg.apply(x.data(), Ax.data());
          for (std::size_t m = 0; m < L.size; ++m)
            r[m] = b[m] - Ax[m];
          const double rn = std::sqrt(L.dot(centring, r.data(), r.data()));
          if (it == 0)
            r0 = rn;
          else if (rn >
                   1e-8 * r0) // above the round-off floor, which grows like N^2
            factor = std::pow(rn / r0, 1.0 / it);
          else
            break;
          if (it == max_cycles)
            break;
          mg.vcycle(r.data(), e.data());
          for (std::size_t m = 0; m < L.size; ++m)
            x[m] += e[m];
        }
      return factor;
    }

    template void
    BoundarySigns::fill_ghosts<double>(
      const Layout &,
      double *,
      int,
      const std::array<std::vector<double>, 6> *,
      bool,
      int) const;
    template void
    BoundarySigns::fill_ghosts<float>(
      const Layout &,
      float *,
      int,
      const std::array<std::vector<double>, 6> *,
      bool,
      int) const;
  } // namespace fluid
} // namespace ifed
