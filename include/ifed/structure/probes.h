// ifed-heart: material points of a structure part, followed through its motion.
#ifndef ifed_structure_probes_h
#define ifed_structure_probes_h

#include <deal.II/lac/trilinos_vector.h>

#include <ifed/structure/part.h>
#include <ifed/structure/structure_parameters.h>

#include <memory>
#include <vector>

namespace ifed
{
  namespace structure
  {
    /**
     * The probes of Structure/Measurements/Probes: each reference point is
     * located once in a locally owned cell of the lowest rank that holds it
     * (a barycentric test on the straight simplex), and its displacement is
     * evaluated there for any displacement vector. Collective.
     */
    template <int dim>
    class MeshProbes
    {
    public:
      /** Throws an InputError naming the probe that lies outside the mesh. */
      MeshProbes(const Part<dim> &part, const std::vector<Probe> &probes);
      ~MeshProbes();

      unsigned int
      size() const
      {
        return n_probes;
      }

      /** The displacement u(X) of every probe (m), on every rank; @p u ghosted.
       * Collective. */
      std::vector<Tensor<1, dim>>
      displacements(const TrilinosWrappers::MPI::Vector &u) const;

      /** The reference points as the part's mapping places them (m). */
      const std::vector<Point<dim>> &
      reference_points() const
      {
        return reference;
      }

    private:
      struct Located;
      const Part<dim>   &part;
      const unsigned int n_probes;
      std::vector<std::unique_ptr<Located>>
                              here; ///< the probes this rank evaluates
      std::vector<Point<dim>> reference;
    };
  } // namespace structure
} // namespace ifed

#endif
