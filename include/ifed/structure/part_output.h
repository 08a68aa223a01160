// ifed-heart: a structure part's VTU/PVD output, one writer for the
// quasi-static and the coupled runs.
#ifndef ifed_structure_part_output_h
#define ifed_structure_part_output_h

#include <deal.II/lac/trilinos_vector.h>

#include <deal.II/numerics/data_out.h>

#include <ifed/structure/part.h>

#include <array>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace ifed
{
  namespace structure
  {
    /**
     * Writes the part as structure_NNNNN.pvtu (one .vtu per rank) and keeps
     * structure.pvd listing every file with its time: the displacement and
     * the caller's nodal fields, and per cell the material id, the rank, the
     * mean fibre direction (reference), the mean J and the mean Cauchy
     * stress of the law at the displacement (int sigma dx / int dx over the
     * deformed cell, the pointwise volumetric law), on the reference or the
     * deformed mesh. Collective.
     */
    template <int dim>
    class PartOutput
    {
    public:
      /** Files <directory>/<base_name>_*.vtu and <base_name>.pvd. */
      PartOutput(const Part<dim>   &part,
                 const std::string &directory,
                 const std::string &base_name = "structure");

      /** A nodal field of the part's displacement space (ghosted), written as a
       * vector. */
      struct NodalField
      {
        std::string                                  name;
        const dealii::TrilinosWrappers::MPI::Vector *values;
      };

      /**
       * Write file @p index at @p time. @p u: the ghosted displacement;
       * @p load scales the active fibre strain and @p active_tension as in
       * the forces; @p deformed: the mesh at X + u (else at X); @p extra adds
       * data of other DoF handlers before the patches are built.
       */
      void
      write(const dealii::TrilinosWrappers::MPI::Vector       &u,
            double                                             time,
            unsigned int                                       index,
            bool                                               deformed,
            double                                             load,
            double                                             active_tension,
            const std::vector<NodalField>                     &fields = {},
            const std::function<void(dealii::DataOut<dim> &)> &extra  = {});

      /** Per active cell (the owned ones filled): the mean J and the mean
       * Cauchy stress. */
      struct CellFields
      {
        dealii::Vector<double> J;
        std::array<dealii::Vector<double>, 6>
          stress; ///< xx, yy, zz, xy, xz, yz
      };
      /** The cell fields write() adds, at the ghosted displacement @p u
       * (arguments as there). */
      CellFields
      cell_fields(const dealii::TrilinosWrappers::MPI::Vector &u,
                  double                                       load,
                  double active_tension) const;

      /** The (time, file) of every file written (kept in checkpoints). */
      std::vector<std::pair<double, std::string>> records;

    private:
      const Part<dim>  &part;
      const std::string directory, base_name;
    };
  } // namespace structure
} // namespace ifed

#endif
