// ifed-heart: volumetric flow through a planar disc or polygon anywhere in
// the fluid box.
#ifndef ifed_fluid_flow_meter_h
#define ifed_fluid_flow_meter_h

#include <array>
#include <string>
#include <vector>

namespace ifed
{
  namespace fluid
  {
    /** A meter of Fluid/Output/Flow meters (SI: m). */
    struct FlowMeterSpec
    {
      std::string name;
      bool        polygon = false;
      /** disc: its centre, unit normal and radius (2D: a segment of half length
       * radius across the normal) */
      std::array<double, 3> centre{{0, 0, 0}}, normal{{0, 0, 0}};
      double                radius = 0;
      /** polygon: the vertices (3D: planar, counter-clockwise about the normal;
       * 2D: a segment's two ends) */
      std::vector<std::array<double, 3>> vertices;
    };

    /**
     * The flow Q = int_S u . n dS through a planar surface S (a disc or a
     * polygon; in 2D a segment, Q per unit depth) by a quadrature on S whose
     * points are at most h/2 apart: a polar rule on discs (Gauss-Legendre in
     * r with weight r, uniform in the angle), Gauss-Legendre on segments, and
     * on polygons a fan of triangles from the vertex mean, each split into
     * congruent sub-triangles with the three-point midpoint rule. The
     * weights sum to the area of S (to round-off), so a uniform velocity
     * gives the exact flow; the velocity at a point is the fluid's
     * (bi/tri)linear interpolation of each component. The volume through S
     * is the trapezoid rule over the sampled flows.
     */
    class FlowMeter
    {
    public:
      /** Build the quadrature of @p spec for the grid spacing @p h. */
      FlowMeter(const FlowMeterSpec &spec, double h, unsigned int dim);

      const std::string &
      name() const
      {
        return spec.name;
      }
      /** The quadrature points on S. */
      const std::vector<std::array<double, 3>> &
      points() const
      {
        return X;
      }
      /** The weights of the points times the unit normal (m^2, 2D: m). */
      const std::vector<std::array<double, 3>> &
      weighted_normals() const
      {
        return wn;
      }
      /** Record the flow @p Q sampled at time @p t: the volume by the trapezoid
       * rule. */
      void
      sample(double t, double Q);
      double
      flow() const
      {
        return last_Q;
      }
      double
      volume() const
      {
        return V;
      }
      /** The state of the trapezoid rule (last sample, volume), for
       * checkpoints. */
      std::array<double, 4>
      state() const
      {
        return {{last_t, last_Q, V, sampled ? 1.0 : 0.0}};
      }
      void
      set_state(const std::array<double, 4> &s)
      {
        last_t  = s[0];
        last_Q  = s[1];
        V       = s[2];
        sampled = s[3] != 0;
      }

    private:
      FlowMeterSpec                      spec;
      std::vector<std::array<double, 3>> X, wn;
      double                             last_t = 0, last_Q = 0, V = 0;
      bool                               sampled = false;
    };

    /**
     * The problems of a meter in a box [lower, upper] of dimension @p dim: ""
     * or a message (a point of S outside the box, a zero normal or radius, a
     * polygon that is not planar or has fewer than 3 vertices).
     */
    std::string
    flow_meter_problem(const FlowMeterSpec         &spec,
                       const std::array<double, 3> &lower,
                       const std::array<double, 3> &upper,
                       unsigned int                 dim);
  } // namespace fluid
} // namespace ifed

#endif
