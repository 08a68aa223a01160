// ifed-heart: spreading and interpolation between points and the fluid's
// staggered grid, across MPI ranks.
#ifndef ifed_coupling_mac_transfer_h
#define ifed_coupling_mac_transfer_h

#include <deal.II/base/point.h>
#include <deal.II/base/tensor.h>

#include <ifed/coupling/kernel.h>
#include <ifed/fluid/grid.h>

#include <array>
#include <vector>

namespace ifed
{
  namespace coupling
  {
    using dealii::Point;
    using dealii::Tensor;

    /**
     * The grid the points meet: the fluid's layout, its lower corner and
     * spacing, and the wall sides (index 2 d + upper) that points may touch.
     */
    struct MacGrid
    {
      fluid::Layout         layout;
      std::array<double, 3> lower;
      double                h;
      std::array<bool, 6>   contact{{false, false, false, false, false, false}};
    };

    /**
     * The discrete delta of a kernel on a MAC grid: each velocity component
     * c lives at the faces normal to c (x_d = lower_d + (i_d + 1/2 [d != c])
     * h).
     *
     *   spread:      f_c(x) += sum_q V_qc delta_h(x - X_q)        (f: force per
     * volume) interpolate: U_qc    = sum_x u_c(x) delta_h(x - X_q) h^dim
     *
     * with delta_h(x) = prod_d phi(x_d / h) / h, so that the two are adjoint:
     * sum_x f . u h^dim = sum_q V_q . U_q. The points are any rank's: each
     * call routes them to the rank whose box holds them (after the periodic
     * wrap), which spreads into a copy of its box widened by the kernel's
     * reach (summed into the owners by Layout::accumulate_ghosts) or
     * interpolates from ghosts filled to that reach, and returns the values
     * to the rank that asked. Every rank calls (collective). A point must
     * keep the kernel's support inside the domain at walls and open sides,
     * except at the contact sides of the grid: there it may lie on the wall
     * or up to a quarter cell beyond it; the force spread beyond the wall is
     * the wall's, and the velocity beyond it is the fluid's ghost values
     * (the reflection of its boundary conditions), which interpolate() reads
     * from the arrays it is given.
     */
    /**
     * Sum the ghost bands of @p w (on @p wide, what spread_into_wide() wrote)
     * into their owners and add the owned entries of the first @p dim
     * components into @p f (on @p layout); @p w must be zeroed again before
     * the next spread. Collective.
     */
    void
    add_spread_to_grid(const fluid::Layout                &wide,
                       const fluid::Layout                &layout,
                       const unsigned int                  dim,
                       std::array<std::vector<double>, 3> &w,
                       std::array<std::vector<double>, 3> &f);

    template <int dim>
    class MacTransfer
    {
    public:
      /** @p reach: the ghost width of the widened box the points spread into
       * (-1: the kernel's reach; several parts' transfers share the widest,
       * so that one accumulation serves all). */
      MacTransfer(const MacGrid &grid, const Kernel &kernel, int reach = -1);

      /**
       * Route this rank's points @p X to the ranks whose boxes hold them and
       * compute their stencils there: the spread and interpolate calls
       * without positions work on these points until the next prepare().
       * Collective.
       */
      void
      prepare(const std::vector<Point<dim>> &X);

      /**
       * Add the spread values @p V of the prepared points (N, or N/m in 2D:
       * force, not density) to @p f, arrays on the grid's layout (owned
       * entries are written, ghosts are left as they were).
       */
      void
      spread(const std::vector<Tensor<1, dim>>  &V,
             std::array<std::vector<double>, 3> &f);

      /** Add the spread values @p V of the prepared points into @p w, arrays
       * on wide_layout() (ghosts included): add_spread_to_grid() then sums
       * them into the grid's layout, for any number of transfers on the
       * same wide layout at once. */
      void
      spread_into_wide(const std::vector<Tensor<1, dim>>  &V,
                       std::array<std::vector<double>, 3> &w);
      /** The grid's box widened by the reach. */
      const fluid::Layout &
      wide_layout() const
      {
        return wide;
      }

      /** U at the prepared points from @p u on the grid's layout (owned entries
       * read). */
      void
      interpolate(const std::array<std::vector<double>, 3> &u,
                  std::vector<Tensor<1, dim>>              &U);

      /** prepare(X), then spread(V, f). */
      void
      spread(const std::vector<Point<dim>>      &X,
             const std::vector<Tensor<1, dim>>  &V,
             std::array<std::vector<double>, 3> &f);

      /** prepare(X), then interpolate(u, U). */
      void
      interpolate(const std::array<std::vector<double>, 3> &u,
                  const std::vector<Point<dim>>            &X,
                  std::vector<Tensor<1, dim>>              &U);

      /**
       * The index of the first point that comes closer to a wall or an open
       * side than the kernel allows (beyond a contact side by more than a
       * quarter cell), over all ranks (-1: none), and its distance in cells
       * (negative beyond the side). Collective.
       */
      long long
      first_point_off_limits(const std::vector<Point<dim>> &X,
                             double &distance_in_cells) const;

      const Kernel &
      kernel() const
      {
        return delta;
      }

    private:
      /** Send this rank's points to the ranks that hold them; @p moved: the
       * received ones. */
      void
      route(const std::vector<Point<dim>> &X, std::vector<Point<dim>> &moved);
      /** The @p values of this rank's points (dim entries each) in the order of
       * the last routing. */
      template <class Values>
      std::vector<double>
      pack(const Values &values) const;
      /**
       * Copy the stored entries of component @p c of @p u that lie beyond a
       * wall or open side into @p w (on `wide`).
       */
      void
      copy_boundary_ghosts(const std::vector<double> &u,
                           int                        c,
                           std::vector<double>       &w) const;
      /** The rank whose box holds (the wrapped) @p x, and @p x wrapped into the
       * periodic box. */
      int
      owner(Point<dim> &x) const;

      const MacGrid grid;
      const Kernel  delta;
      fluid::Layout wide; ///< the box with the kernel's reach as ghosts
      std::array<std::vector<int>, 3>
                         box_of_cell; ///< per direction: cell -> box coordinate
      std::array<int, 3> n_boxes{{1, 1, 1}};
      std::vector<int>   rank_of; ///< box coordinates (lexicographic) -> rank
      std::array<std::vector<double>, 3> work;
      /** The weights along direction @p d of component @p c's faces. */
      const double *
      weights_of(const unsigned int c, const unsigned int d) const
      {
        return weights_along[d][d == c ? 0 : 1].data();
      }
      // the last routing: per destination rank the indices of this rank's
      // points (unused on one rank, where every point stays in its order)
      const bool                            local_only;
      std::vector<std::vector<std::size_t>> sent;
      std::vector<int>                      send_counts,
        recv_counts; ///< doubles per rank (dim per point)
      std::size_t n_received = 0, n_sent = 0;
      // the stencils of the received points: per direction d and shift
      // (0: at integers, the faces normal to d; 1: at half-integers, the
      // faces normal to the other directions) the weights [q][k], shared by
      // the components; per component the index in `wide` of the first
      // touched entry
      std::array<std::array<std::vector<double>, 2>, 3> weights_along;
      std::array<std::vector<std::size_t>, 3>           first_entry;
      std::vector<double>
        values; ///< per point dim values, in the received order
      // prepare()'s scratch: the received points, one direction's grid
      // coordinates, and per direction and shift the first index
      std::vector<Point<dim>>                        routed_points;
      std::vector<double>                            grid_coordinate;
      std::array<std::array<std::vector<int>, 2>, 3> first_index;
    };
  } // namespace coupling
} // namespace ifed

#endif
