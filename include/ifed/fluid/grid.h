// ifed-heart: the Cartesian grid of the fluid and its MPI box decomposition.
//
// Every array of the fluid (cell-centred pressure, face-centred velocity
// components, multigrid levels) lives on a Layout: the rank's box of cells
// [begin, end) in global cell indices, widened by `ghost` cells on every
// side. A face-centred component d stores at index i the face at the lower
// side of cell i (x_d = lower_d + i h); the rank owns the faces of its cells
// and, on a non-periodic upper boundary, face n_d too (stored at index end_d,
// inside the ghost band, which the exchange never writes there).
//
// The arrays are double or float (the single-precision multigrid levels):
// the exchange and the dot products are templates, instantiated for both.
//
// Internally three directions are always used; in 2D the third has extent 1
// and no ghosts, so that every kernel is one loop nest for both dimensions.
#ifndef ifed_fluid_grid_h
#define ifed_fluid_grid_h

#include <array>
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include <mpi.h>

namespace ifed
{
  namespace fluid
  {
    using Index3 = std::array<int, 3>;

    /** The two directions other than @p d, in increasing order (a side's
     * tangential axes). */
    inline void
    other_directions(const unsigned int d, unsigned int &a, unsigned int &b)
    {
      a = (d == 0) ? 1 : 0;
      b = (d == 2) ? 1 : 2;
    }

    /** Names of the box sides, index 2 d + (upper ? 1 : 0). */
    inline const char *
    side_name(const unsigned int side)
    {
      static const char *names[6] = {"x-", "x+", "y-", "y+", "z-", "z+"};
      return names[side];
    }

    /** The index 2 d + (upper ? 1 : 0) of the side named @p name among the
     * first 2 @p dim, or -1. */
    inline int
    side_index(const std::string &name, const unsigned int dim = 3)
    {
      for (unsigned int side = 0; side < 2 * dim; ++side)
        if (name == side_name(side))
          return int(side);
      return -1;
    }

    /** The MPI datatype of an array's entries. */
    inline MPI_Datatype
    mpi_datatype(const double *)
    {
      return MPI_DOUBLE;
    }
    inline MPI_Datatype
    mpi_datatype(const float *)
    {
      return MPI_FLOAT;
    }

    class Layout
    {
    public:
      Layout() = default;

      /**
       * A box [begin, end) of an n-cell grid on @p comm (a Cartesian
       * communicator, or MPI_COMM_SELF for a grid every rank holds whole).
       * @p neighbours[d][0/1] are the ranks below / above in direction d
       * (MPI_PROC_NULL on a non-periodic boundary).
       */
      Layout(MPI_Comm                                 comm,
             unsigned int                             dim,
             const Index3                            &n,
             const std::array<bool, 3>               &periodic,
             const Index3                            &begin,
             const Index3                            &end,
             int                                      ghost,
             const std::array<std::array<int, 2>, 3> &neighbours);

      /** The same grid on every rank (no communication). */
      static Layout
      replicated(unsigned int               dim,
                 const Index3              &n,
                 const std::array<bool, 3> &periodic,
                 int                        ghost);

      /** This box coarsened by 2 in every direction (begin, end must be even).
       */
      Layout
      coarsened(int ghost) const;

      std::size_t
      index(const int i, const int j, const int k) const
      {
        return std::size_t(i - lo[0]) + std::size_t(j - lo[1]) * stride[1] +
               std::size_t(k - lo[2]) * stride[2];
      }

      bool
      lower_boundary(const unsigned int d) const
      {
        return d < dim && !periodic[d] && begin[d] == 0;
      }
      bool
      upper_boundary(const unsigned int d) const
      {
        return d < dim && !periodic[d] && end[d] == n[d];
      }

      /** Owned index range [b, e) of an array centred on cells (c = -1) or on
       * faces normal to c. */
      void
      owned_range(const int c, Index3 &b, Index3 &e) const;

      /**
       * Fill the ghost bands (corners included) from the neighbours: the
       * innermost @p width layers (default: all of them).
       */
      template <typename Number>
      void
      exchange(Number *data, int width = -1) const;
      template <typename Number>
      void
      exchange(std::vector<Number> &v, int width = -1) const
      {
        exchange(v.data(), width);
      }

      /**
       * exchange() in two halves, so that work on the points away from the
       * slowest direction's sides can overlap the messages: start_exchange()
       * fills the ghosts of every direction but the slowest one and posts
       * the slowest one's messages to other ranks; finish_exchange() waits
       * for them and stores the received ghosts. Returns false (and has
       * done the whole exchange) when the slowest direction has no other
       * rank to talk to. Between the two calls the owned planes next to the
       * slowest direction's sides are being sent and must not change, and
       * its ghost bands are stale. @p before_sending runs after the other
       * directions are filled and before the messages are posted (to fill
       * the ghosts beyond physical boundaries, which are part of the sent
       * planes). @p last_width (if >= 0) is the slowest direction's width.
       */
      /** exchange() of direction @p d only. */
      template <typename Number>
      void
      exchange_along(Number *data, unsigned int d, int width = -1) const;

      template <typename Number>
      bool
      start_exchange(Number                      *data,
                     int                          width,
                     const std::function<void()> &before_sending,
                     int                          last_width = -1) const;
      template <typename Number>
      void
      finish_exchange(Number *data) const;
      /**
       * Lets the posted messages move on (MPI progresses a large message
       * only inside MPI calls): call it now and then between start_exchange()
       * and finish_exchange(), so that a rank that is late does not hold the
       * other one up.
       */
      void
      progress_exchange() const;

      /**
       * The reverse of exchange(), for values spread into the ghost bands:
       * each ghost entry that another rank (or this one, across a periodic
       * side) owns is added to its owner's entry and set to zero. Ghosts
       * beyond a wall or an open side are not touched (no rank owns them).
       * Collective on the layout's communicator.
       */
      void
      accumulate_ghosts(double *data) const;
      void
      accumulate_ghosts(std::vector<double> &v) const
      {
        accumulate_ghosts(v.data());
      }

      /** Every rank's box [begin, end) (index = rank in comm). Collective. */
      std::vector<std::array<Index3, 2>>
      boxes() const;

      /** The same box and neighbours with @p ghost ghost layers (e.g. a
       * kernel's reach). */
      Layout
      with_ghost(int ghost) const;

      /** Sum of x*y over the owned entries of a (c-centred) array, over all
       * ranks. */
      template <typename Number>
      double
      dot(const int c, const Number *x, const Number *y) const;

      /** Local (not reduced) sum over owned entries (accumulated in double). */
      template <typename Number>
      double
      local_dot(const int c, const Number *x, const Number *y) const;

      MPI_Comm                   comm        = MPI_COMM_SELF;
      bool                       distributed = false;
      unsigned int               dim         = 2;
      Index3                     n{{1, 1, 1}};
      std::array<bool, 3>        periodic{{false, false, false}};
      Index3                     begin{{0, 0, 0}}, end{{1, 1, 1}};
      int                        ghost = 0;
      Index3                     gw{{0, 0, 0}};  // ghost width per direction
      Index3                     lo{{0, 0, 0}};  // first stored index
      Index3                     ext{{1, 1, 1}}; // stored extent
      std::array<std::size_t, 3> stride{{1, 1, 1}};
      std::size_t                size = 1;
      std::array<std::array<int, 2>, 3> neighbours{};
      int                               rank = 0;

      /** Wall time spent in exchange() on this rank, all layouts. */
      static double exchange_seconds;
      /** Exchanges (of one direction) that sent messages to another rank, all
       * layouts. */
      static unsigned long message_rounds;

    private:
      /** Fill the ghosts of direction d (copy, or messages; blocking). */
      template <typename Number>
      void
      exchange_direction(Number *data, unsigned int d, int width) const;
      // The parts of exchange_direction(): slab(s0, sa, sb) sets [sa, sb) to
      // the slab [s0, s0 + g) in direction d.
      /** Direction d periodic onto this rank: copies the owned slabs into the
       * ghost bands. */
      template <typename Number, typename Slab>
      void
      copy_periodic_slabs(Number      *data,
                          unsigned int d,
                          int          g,
                          const Slab  &slab) const;
      /** Direction d with other ranks: messages of @p count entries. */
      template <typename Number, typename Slab>
      void
      exchange_slabs(Number      *data,
                     unsigned int d,
                     int          g,
                     std::size_t  count,
                     const Slab  &slab) const;
      /** Copies the box [sa, sb) of @p data into @p buffer, row by row. */
      template <typename Number>
      void
      pack_slab(const Number *data,
                const Index3 &sa,
                const Index3 &sb,
                Number       *buffer) const;
      /** The reverse of pack_slab(). */
      template <typename Number>
      void
      unpack_slab(Number       *data,
                  const Index3 &sa,
                  const Index3 &sb,
                  const Number *buffer) const;

      /** A buffer of at least @p count entries of Number (double storage,
       * reused). */
      template <typename Number>
      static Number *
      buffer_of(std::vector<double> &storage, std::size_t count)
      {
        storage.resize((count * sizeof(Number) + sizeof(double) - 1) /
                       sizeof(double));
        return reinterpret_cast<Number *>(storage.data());
      }

      mutable std::array<std::vector<double>, 2> send_buffer,
        recv_buffer; ///< per direction
      /** The pending messages of start_exchange(). */
      mutable MPI_Request pending[4];
      mutable int         n_pending = 0, pending_width = 0;
      mutable bool        pending_done = false;
    };

    /**
     * The box decomposition of an n-cell grid over the ranks of @p comm:
     * a Cartesian communicator (MPI_Dims_create), each direction split into
     * nearly equal parts in units of the largest power of two that leaves at
     * least one unit per rank (so that multigrid can coarsen the boxes).
     * Throws InputError when a box would be thinner than @p ghost cells.
     */
    Layout
    decompose(MPI_Comm                   comm,
              unsigned int               dim,
              const Index3              &n,
              const std::array<bool, 3> &periodic,
              int                        ghost);
  } // namespace fluid
} // namespace ifed

#endif
