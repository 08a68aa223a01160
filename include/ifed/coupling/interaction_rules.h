// ifed-heart: the elemental coupling's rules per element: an element with m
// points per direction (Coupling/Point density) gets one of these.
#ifndef ifed_coupling_interaction_rules_h
#define ifed_coupling_interaction_rules_h

#include <deal.II/base/quadrature.h>

namespace ifed
{
  namespace coupling
  {
    /** The collapsed (Duffy) m^dim Gauss rule on the unit simplex (exact to
     * degree 2m - 1 in 2D, 2m - 3 in 3D). */
    template <int dim>
    dealii::Quadrature<dim>
    collapsed_gauss_rule(unsigned int m);

    /**
     * The rule by degree (Coupling/Interaction points = degree): the spacing
     * of m Gauss points per direction with the fewest points, a symmetric
     * Witherden-Vincent rule with positive weights exact to degree 2m - 1
     * (up to m = 7 in 2D, 5 in 3D), or copies of one on the simplex's
     * 2^dim, 4^dim, 8^dim congruent sub-simplices with m_sub copies >= m,
     * or the collapsed Gauss rule.
     */
    template <int dim>
    dealii::Quadrature<dim>
    degree_rule(unsigned int m);

    /**
     * The rule by spacing (Coupling/Interaction points = spacing): the fewest
     * points of a symmetric Witherden-Vincent rule (odd or even order), on
     * the simplex or on its 2^dim, 4^dim, 8^dim sub-simplices, exact to
     * @p min_degree, with at least m^dim / dim! points: per reference area
     * (volume) as many as m^dim Gauss points on the unit square (cube).
     * Falls back to the collapsed Gauss rule.
     */
    template <int dim>
    dealii::Quadrature<dim>
    spacing_rule(unsigned int m, unsigned int min_degree);
  } // namespace coupling
} // namespace ifed

#endif
