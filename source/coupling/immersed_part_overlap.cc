#include <deal.II/base/mpi.h>

#include <deal.II/numerics/rtree.h>

#include <ifed/coupling/immersed_part.h>

#include <Epetra_Vector.h>

namespace ifed
{
  namespace coupling
  {
    using namespace dealii;

    namespace
    {
      /** Whether @p p lies inside the simplex @p v (dim + 1 vertices) by more
       * than @p margin in barycentric coordinates. */
      template <int dim>
      bool
      strictly_inside(const std::vector<Point<dim>> &v,
                      const Point<dim>              &p,
                      const double                   margin)
      {
        Tensor<2, dim> A;
        for (unsigned int i = 0; i < dim; ++i)
          for (unsigned int c = 0; c < dim; ++c)
            A[c][i] = v[i + 1][c] - v[0][c];
        const Tensor<1, dim> lambda = invert(A) * (p - v[0]);
        double               sum    = 0;
        for (unsigned int i = 0; i < dim; ++i)
          {
            if (!(lambda[i] > margin))
              return false;
            sum += lambda[i];
          }
        return 1 - sum > margin;
      }
    } // namespace

    template <int dim>
    std::vector<Point<dim>>
    ImmersedPart<dim>::all_reference_nodes() const
    {
      const double           *X0 = part.reference_position.trilinos_vector()[0];
      std::vector<Point<dim>> X(nodes.size());
      for (std::size_t q = 0; q < nodes.size(); ++q)
        for (unsigned int c = 0; c < dim; ++c)
          X[q][c] = X0[node_reference_lids[q][c]];
      std::vector<Point<dim>> all;
      for (const auto &from_rank : Utilities::MPI::all_gather(comm, X))
        all.insert(all.end(), from_rank.begin(), from_rank.end());
      return all;
    }

    template <int dim>
    unsigned long long
    ImmersedPart<dim>::count_points_inside(
      const std::vector<Point<dim>> &points) const
    {
      namespace bgi                  = boost::geometry::index;
      const auto              tree   = pack_rtree(points);
      unsigned long long      inside = 0;
      std::vector<Point<dim>> vertices;
      std::vector<Point<dim>> candidates;
      for (const auto &cell : part.dof_handler.active_cell_iterators())
        if (cell->is_locally_owned())
          {
            vertices.clear();
            for (const unsigned int v : cell->vertex_indices())
              vertices.push_back(cell->vertex(v));
            candidates.clear();
            tree.query(bgi::intersects(BoundingBox<dim>(vertices)),
                       std::back_inserter(candidates));
            // the parts' meshes are simplices (affine): barycentric
            // coordinates; a point on a face or vertex does not count
            for (const auto &p : candidates)
              if (vertices.size() == dim + 1 &&
                  strictly_inside(vertices, p, 1e-10))
                ++inside;
          }
      return Utilities::MPI::sum(inside, comm);
    }

#define IFED_INSTANTIATE(dim)                                               \
  template std::vector<Point<dim>> ImmersedPart<dim>::all_reference_nodes() \
    const;                                                                  \
  template unsigned long long ImmersedPart<dim>::count_points_inside(       \
    const std::vector<Point<dim>> &points) const;

    IFED_INSTANTIATE(2)
    IFED_INSTANTIATE(3)
#undef IFED_INSTANTIATE
  } // namespace coupling
} // namespace ifed
