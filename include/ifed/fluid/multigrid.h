// ifed-heart: matrix-free geometric multigrid for (alpha - beta Laplacian) on
// one staggered-grid array (cell-centred pressure or a face-centred velocity
// component), MPI-parallel, with the coarse levels gathered onto every rank.
#ifndef ifed_fluid_multigrid_h
#define ifed_fluid_multigrid_h

#include <ifed/fluid/grid.h>

#include <array>
#include <functional>
#include <initializer_list>
#include <map>
#include <memory>
#include <tuple>
#include <vector>

namespace ifed
{
  namespace fluid
  {
    /**
     * Whether the boundary point @p x on side @p side (2 d + upper) belongs to
     * an open (traction) region; elsewhere the boundary is a wall.
     */
    using OpenTest =
      std::function<bool(unsigned int side, const std::array<double, 3> &x)>;

    /**
     * The homogeneous boundary rule of an array at every boundary point, as
     * a reflection sign: ghost(-1-m) = sign * x(m) for cell-centred
     * directions; for the normal direction of a face-centred component, sign
     * -1 marks a fixed (Dirichlet) boundary face and +1 an unknown one whose
     * ghosts mirror (open boundary, du_n/dn = 0).
     *   pressure:            wall -> +1 (Neumann), open -> -1 (p = 0)
     *   tangential velocity: -1 everywhere (u_t = 0 on walls and openings)
     *   normal velocity:     wall -> -1 (u_n given), open -> +1
     */
    class BoundarySigns
    {
    public:
      BoundarySigns() = default;
      BoundarySigns(const Layout                &layout,
                    int                          centring,
                    const std::array<double, 3> &lower,
                    double                       h,
                    const OpenTest              &is_open);

      signed char
      sign(unsigned int side, int a, int b) const
      {
        return signs[side][std::size_t(a) + std::size_t(b) * plane_ext[side]];
      }

      /**
       * Fill the innermost @p width ghost layers of @p x by reflection
       * (after Layout::exchange): homogeneous, or through the boundary
       * values @p values (per side, on the plane of stored points); with
       * @p quadratic the first ghost of a Dirichlet cell-centred array is
       * extrapolated quadratically through the wall value. With
       * @p only_direction >= 0 only the two sides normal to it.
       */
      template <typename Number>
      void
      fill_ghosts(const Layout                             &layout,
                  Number                                   *x,
                  int                                       width     = -1,
                  const std::array<std::vector<double>, 6> *values    = nullptr,
                  bool                                      quadratic = false,
                  int only_direction = -1) const;

      /** Whether every boundary point is of the Neumann kind (a singular
       * Laplacian). */
      bool all_neumann = true;
      /** Whether some boundary point is open. */
      bool any_open = false;

      int                                     centring = -1;
      std::array<std::vector<signed char>, 6> signs;
      std::array<std::size_t, 6>              plane_ext{};
    };

    struct MultigridParameters
    {
      unsigned int pre_smoothing  = 2;
      unsigned int post_smoothing = 2;
      /** Coarse grids with at most this many cells are gathered onto every
       * rank. */
      unsigned int gather_cells = 8192;
      /** Sweeps on the coarsest level (stopped early at 1e-10 reduction). */
      unsigned int coarse_sweeps = 400;
      /**
       * When d = alpha h^2 / (2 dim beta) exceeds this (a Helmholtz operator
       * dominated by its diagonal, e.g. rho/dt against mu/h^2 at the small
       * time steps of FSI), a "V-cycle" is pre_smoothing sweeps on the fine
       * level only: a Gauss-Seidel sweep reduces even the smoothest error by
       * about 1/(1 + d)^2, so from d = 1 on two sweeps reduce it as much as a
       * V-cycle does, at a third of its work.
       */
      double smoother_only_dominance = 1;
      /**
       * Both colours of a Gauss-Seidel sweep in one pass over the arrays
       * (false: a red pass, then a black pass; the same arithmetic, kept as
       * the reference of tests/unit/multigrid_fused_smoother).
       */
      bool fused_smoothing = true;
      /**
       * With another rank across the slowest direction, a fused sweep
       * exchanges two ghost planes once and updates the inner planes while
       * they are in flight, and a residual its inner planes (false: two
       * exchanges per sweep, each before the work; the same arithmetic).
       */
      bool overlap_exchange = true;
      /**
       * V-cycles in single precision: b is rounded to float on entry, every
       * level (smoothing, residuals, transfers, ghost exchange) works on
       * float arrays, and x is returned in double. Half the memory traffic
       * of the cycles; as the preconditioner of a flexible Krylov method
       * whose residuals are double, the solution still reaches the outer
       * tolerance (the cycle is an approximate inverse either way). Not
       * for smoother-only cycles (see smoother_only_dominance), which stay
       * double: rounding b and x would cost more than their sweeps save.
       */
      bool single_precision = false;
    };

    /** V-cycles for alpha u - beta Lap u = b with homogeneous boundary rules.
     */
    class Multigrid
    {
    public:
      Multigrid(const Layout                &fine,
                int                          centring,
                const std::array<double, 3> &lower,
                double                       h,
                const OpenTest              &is_open,
                const MultigridParameters   &parameters);

      void
      set_coefficients(double alpha, double beta);

      /**
       * x = one V-cycle applied to b from x = 0 (arrays on the fine layout).
       * The ghost entries of b are overwritten (with copies of the owners'
       * values); its owned entries are not changed.
       */
      void
      vcycle(const double *b, double *x);

      /** y = A x on the fine layout (x: ghosts are filled here). */
      void
      apply(double *x, double *y);

      /** Whether a V-cycle is only fine-level smoothing (diagonally dominant
       * operator). */
      bool
      is_smoother_only() const
      {
        return smoother_only;
      }

      /** Whether the operator has constants as a null space. */
      bool
      singular() const
      {
        return is_singular;
      }

      /** Set the fixed (Dirichlet) boundary nodes of a fine-level array to
       * zero. */
      void
      zero_fixed(double *x) const;

      /** Remove the mean over the owned entries (singular operators only:
       * periodic or Neumann). */
      void
      remove_mean(const Layout &layout, double *x) const;

      /** V-cycles applied so far. */
      unsigned long
      vcycles() const
      {
        return n_vcycles;
      }

      unsigned int
      n_levels() const
      {
        return levels.size();
      }
      const Layout &
      level_layout(unsigned int l) const
      {
        return levels[l].layout;
      }

      const BoundarySigns &
      fine_signs() const
      {
        return levels[0].signs;
      }

    private:
      struct Level
      {
        Layout        layout;
        BoundarySigns signs;
        double        h = 1;
        bool          gathered_from_finer =
          false; // this level is replicated, its finer one is not
        // points whose update differs from the plain stencil: index, factor
        std::array<std::vector<std::pair<std::size_t, double>>, 2> fixes;
        // x, b, r: the level's arrays (not x, b on the finest level in
        // double precision: those are the caller's); saved: scratch of the
        // smoother. In the precision of the cycles (the other set is empty).
        template <typename Number>
        struct Arrays
        {
          std::vector<Number> x, b, r, saved;
        };
        std::tuple<Arrays<double>, Arrays<float>> arrays;
        template <typename Number>
        Arrays<Number> &
        data()
        {
          return std::get<Arrays<Number>>(arrays);
        }
        double inv_diag = 0;
        // sides whose ghosts hold values of the other colour (exchanged, or
        // mirrored about a boundary node)
        std::array<bool, 3> exchanged_lower{{false, false, false}},
          exchanged_upper{{false, false, false}};
        // Across the slowest direction, sides with another rank: each sweep
        // also updates the red points of the first ghost plane there (from a
        // two-plane exchange, with the same arithmetic as their owner), so
        // that no black point waits for a second exchange; shell_fixes are
        // the boundary factors of those red ghost points.
        bool shell_lower = false, shell_upper = false;
        std::vector<std::pair<std::size_t, double>> shell_fixes;
        // sides whose black points wait for the ghosts to be filled again
        std::array<bool, 3> defer_lower{{false, false, false}},
          defer_upper{{false, false, false}};
        // black points next to such a side: updated after the ghosts are filled
        // again
        struct Deferred
        {
          std::size_t index  = 0;
          bool        fixed  = false;
          double      factor = 1;
        };
        std::vector<Deferred> deferred;
      };

      // The cycles' parts, for arrays of double or float (Number).
      template <typename Number>
      void
      fill_ghosts(Level &level, Number *x) const;
      template <typename Number>
      void
      residual(Level &level, const Number *b, Number *x, Number *r);
      /** r = b - A x on the owned rows of the box [lb, le) (ghosts filled). */
      template <typename Number>
      static void
      residual_rows(const Layout  &L,
                    const Number  *b,
                    const Number  *x,
                    Number        *r,
                    const Index3  &lb,
                    const Index3  &le,
                    Number         c,
                    Number         D0,
                    std::ptrdiff_t sy,
                    std::ptrdiff_t sz);
      template <typename Number>
      void
      smooth(Level        &level,
             const Number *b,
             Number       *x,
             unsigned int  sweeps,
             bool          zero_start = false);
      template <typename Number, typename UpdateRow>
      void
      smooth_with_shell(Level           &level,
                        const Number    *b,
                        Number          *x,
                        unsigned int     sweeps,
                        bool             zero_start,
                        const UpdateRow &update_row);
      /** The black points next to deferred sides, after the ghosts are filled
       * again. */
      template <typename Number>
      void
      update_deferred(Level        &level,
                      const Number *b,
                      Number       *x,
                      bool          local_fill) const;
      /** The ghost planes of b that the smoother's ghost-plane updates read. */
      template <typename Number>
      void
      prepare_rhs(Level &level, const Number *b) const;
      template <typename Number>
      void
      smooth_two_pass(Level        &level,
                      const Number *b,
                      Number       *x,
                      unsigned int  sweeps);
      // One direction of a grid transfer: for the target indices begin,
      // begin + 1, ...: the source indices and weights of each.
      struct Transfer1D
      {
        int                       begin = 0;
        std::vector<int>          indices;
        std::vector<double>       weights;
        std::vector<unsigned int> offset{
          0}; // target a: entries offset[a] .. offset[a + 1]
        /** Empty tables for the target indices from @p first on. */
        void
        reset(const int first)
        {
          begin = first;
          indices.clear();
          weights.clear();
          offset.assign(1, 0);
        }
        void
        push(std::initializer_list<int> i, std::initializer_list<double> w)
        {
          indices.insert(indices.end(), i);
          weights.insert(weights.end(), w);
          offset.push_back(unsigned(indices.size()));
        }
        /** Number of target indices. */
        int
        size() const
        {
          return int(offset.size()) - 1;
        }
      };
      template <typename Number>
      void
      transfer_rows(const std::array<Transfer1D, 3> &t,
                    const Layout                    &source_layout,
                    const Number                    *source,
                    const Layout                    &target_layout,
                    Number                          *target,
                    bool                             add);
      template <typename Number>
      void
      restrict_to(const Level &fine, const Number *r, Level &coarse, Number *b);
      template <typename Number>
      void
      prolongate_add(const Level &coarse,
                     Number      *xc,
                     const Level &fine,
                     Number      *x);
      template <typename Number>
      void
      cycle(unsigned int l, const Number *b, Number *x);
      /** vcycle() in the precision Number (b and x on the fine layout, that
       * precision). */
      template <typename Number>
      void
      vcycle_in(const Number *b, Number *x);
      template <typename Number>
      void
      remove_mean_in(const Layout &layout, Number *x) const;
      void
      build_fixes(Level &level);
      /** index -> (diagonal, fixed) */
      using BoundaryPoints = std::map<std::size_t, std::pair<double, bool>>;
      /** The points of the box [b, e) next to a boundary side (not normal to
       * direction @p skip). */
      BoundaryPoints
      collect_boundary_points(const Level  &level,
                              const Index3 &b,
                              const Index3 &e,
                              int           skip,
                              double        c,
                              double        D0) const;
      void
      build_shell_fixes(Level        &level,
                        const Index3 &b,
                        const Index3 &e,
                        unsigned int  s,
                        double        c,
                        double        D0) const;
      void
      build_deferred(Level        &level,
                     const Index3 &b,
                     const Index3 &e,
                     unsigned int  s) const;

      int                   centring;
      std::array<double, 3> lower;
      MultigridParameters   prm;
      double                alpha = 0, beta = 1;
      bool                  is_singular   = false;
      bool                  smoother_only = false;
      double                dominance     = 0;
      unsigned long         n_vcycles     = 0;
      std::vector<Level>    levels;
      std::vector<double>   line; // scratch of transfer_rows
      std::array<std::vector<int>, 3>
        term_index; // transfer_rows: row stencil, term q of point a
      std::array<std::vector<double>, 3> term_weight;
    };

    /**
     * A right-hand side on @p layout that depends only on the global indices
     * (the same on any rank count), with the mean removed for a singular
     * operator and zero at the fixed boundary nodes.
     */
    std::vector<double>
    deterministic_rhs(const Multigrid &mg, const Layout &layout, int centring);

    /**
     * The residual reduction per V-cycle of x <- x + V(b - A x) for a
     * deterministic, rank-independent right-hand side: the geometric mean over
     * the cycles before the residual reaches 1e-8 of its start (the round-off
     * floor of the residual grows like N^2) (at most
     * @p max_cycles). @p mg must be built on @p layout.
     */
    double
    measure_vcycle_factor(Multigrid    &mg,
                          const Layout &layout,
                          int           centring,
                          unsigned int  max_cycles = 10);
  } // namespace fluid
} // namespace ifed

#endif
