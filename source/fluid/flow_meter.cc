// ifed-heart: flow meters on planar discs and polygons.
#include <deal.II/base/quadrature_lib.h>

#include <ifed/fluid/flow_meter.h>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace ifed
{
  namespace fluid
  {
    namespace
    {
      using Vec = std::array<double, 3>;

      Vec
      axpy(const Vec &x, const double a, const Vec &y)
      {
        return {{x[0] + a * y[0], x[1] + a * y[1], x[2] + a * y[2]}};
      }
      Vec
      cross(const Vec &a, const Vec &b)
      {
        return {{a[1] * b[2] - a[2] * b[1],
                 a[2] * b[0] - a[0] * b[2],
                 a[0] * b[1] - a[1] * b[0]}};
      }
      double
      dot(const Vec &a, const Vec &b)
      {
        return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
      }
      double
      norm(const Vec &a)
      {
        return std::sqrt(dot(a, a));
      }
      Vec
      scaled(const Vec &a, const double s)
      {
        return {{s * a[0], s * a[1], s * a[2]}};
      }

      /** Two unit tangents of the unit normal @p n (3D). */
      void
      tangents(const Vec &n, Vec &t1, Vec &t2)
      {
        // the axis least aligned with n
        const Vec axis =
          std::abs(n[0]) <= std::abs(n[1]) && std::abs(n[0]) <= std::abs(n[2])
            ? Vec{{1, 0, 0}}
          : std::abs(n[1]) <= std::abs(n[2]) ? Vec{{0, 1, 0}}
                                             : Vec{{0, 0, 1}};
        t1 = cross(n, axis);
        t1 = scaled(t1, 1.0 / norm(t1));
        t2 = cross(n, t1);
      }

      /** The vector area of the polygon (3D) and its vertex mean. */
      Vec
      vector_area(const std::vector<Vec> &v, Vec &mean)
      {
        mean = {{0, 0, 0}};
        for (const auto &x : v)
          mean = axpy(mean, 1.0 / v.size(), x);
        Vec a{{0, 0, 0}};
        for (std::size_t i = 0; i < v.size(); ++i)
          a = axpy(a,
                   0.5,
                   cross(axpy(v[i], -1, mean),
                         axpy(v[(i + 1) % v.size()], -1, mean)));
        return a;
      }
    } // namespace

    FlowMeter::FlowMeter(const FlowMeterSpec &spec_,
                         const double         h,
                         const unsigned int   dim)
        : spec(spec_)
    {
      const double spacing = 0.5 * h;
      auto         add     = [&](const Vec &x, const double w, const Vec &n) {
        X.push_back(x);
        wn.push_back(scaled(n, w));
      };
      // a segment from a to b with the unit normal n (2D)
      auto segment = [&](const Vec &a, const Vec &b, const Vec &n) {
        const double            L = norm(axpy(b, -1, a));
        const dealii::QGauss<1> g(
          std::max(2u, (unsigned int)std::ceil(L / spacing)));
        for (unsigned int q = 0; q < g.size(); ++q)
          add(axpy(a, g.point(q)[0], axpy(b, -1, a)), g.weight(q) * L, n);
      };
      if (!spec.polygon)
        {
          const Vec n = scaled(spec.normal, 1.0 / norm(spec.normal));
          if (dim == 2)
            {
              const Vec t{{-n[1], n[0], 0}};
              segment(axpy(spec.centre, -spec.radius, t),
                      axpy(spec.centre, spec.radius, t),
                      n);
            }
          else
            {
              // r dr dtheta: Gauss-Legendre in s = r/R with weight s, uniform
              // in theta
              Vec t1, t2;
              tangents(n, t1, t2);
              const double            R = spec.radius;
              const dealii::QGauss<1> g(
                std::max(2u, (unsigned int)std::ceil(R / spacing)));
              const unsigned int n_theta =
                std::max(8u, (unsigned int)std::ceil(2 * M_PI * R / spacing));
              for (unsigned int q = 0; q < g.size(); ++q)
                for (unsigned int j = 0; j < n_theta; ++j)
                  {
                    const double s     = g.point(q)[0],
                                 theta = 2 * M_PI * (j + 0.5) / n_theta;
                    const Vec x =
                      axpy(axpy(spec.centre, R * s * std::cos(theta), t1),
                           R * s * std::sin(theta),
                           t2);
                    add(x, g.weight(q) * s * R * R * 2 * M_PI / n_theta, n);
                  }
            }
          return;
        }
      const auto &v = spec.vertices;
      if (dim == 2)
        {
          const Vec d = axpy(v[1], -1, v[0]);
          segment(v[0], v[1], scaled(Vec{{d[1], -d[0], 0}}, 1.0 / norm(d)));
          return;
        }
      // a fan of triangles (mean, v_i, v_i+1), each in k^2 congruent pieces
      // with the edge-midpoint rule; signed areas along the polygon's normal
      Vec       mean;
      const Vec area = vector_area(v, mean);
      const Vec n    = scaled(area, 1.0 / norm(area));
      for (std::size_t i = 0; i < v.size(); ++i)
        {
          const Vec   &a = mean, &b = v[i], &c = v[(i + 1) % v.size()];
          const Vec    ab = axpy(b, -1, a), ac = axpy(c, -1, a);
          const double longest =
            std::max({norm(ab), norm(ac), norm(axpy(c, -1, b))});
          const int    k     = std::max(1, int(std::ceil(longest / spacing)));
          const double piece = 0.5 * dot(cross(ab, ac), n) / (k * k);
          auto         at    = [&](const double i_, const double j_) {
            return axpy(axpy(a, i_ / k, ab), j_ / k, ac);
          };
          auto midpoints = [&](const std::array<double, 6> &ij) {
            for (int e = 0; e < 3; ++e)
              {
                const int f = (e + 1) % 3;
                add(at(0.5 * (ij[2 * e] + ij[2 * f]),
                       0.5 * (ij[2 * e + 1] + ij[2 * f + 1])),
                    piece / 3,
                    n);
              }
          };
          for (int p = 0; p < k; ++p)
            for (int q = 0; p + q < k; ++q)
              {
                midpoints({{double(p),
                            double(q),
                            p + 1.0,
                            double(q),
                            double(p),
                            q + 1.0}});
                if (p + q < k - 1)
                  midpoints({{p + 1.0,
                              double(q),
                              double(p),
                              q + 1.0,
                              p + 1.0,
                              q + 1.0}});
              }
        }
    }

    void
    FlowMeter::sample(const double t, const double Q)
    {
      if (sampled)
        V += 0.5 * (last_Q + Q) * (t - last_t);
      last_t  = t;
      last_Q  = Q;
      sampled = true;
    }

    std::string
    flow_meter_problem(const FlowMeterSpec &spec,
                       const Vec           &lower,
                       const Vec           &upper,
                       const unsigned int   dim)
    {
      std::vector<Vec> extreme; // points whose box contains S
      if (!spec.polygon)
        {
          if (!(norm(spec.normal) > 0))
            return "its normal is zero";
          if (!(spec.radius > 0))
            return "its radius is not positive";
          const Vec n = scaled(spec.normal, 1.0 / norm(spec.normal));
          for (unsigned int d = 0; d < dim; ++d)
            {
              // the extent of the disc (segment) along axis d
              const double e =
                spec.radius * std::sqrt(std::max(0.0, 1 - n[d] * n[d]));
              Vec lo = spec.centre, hi = spec.centre;
              lo[d] -= e;
              hi[d] += e;
              extreme.push_back(lo);
              extreme.push_back(hi);
            }
        }
      else
        {
          const auto &v = spec.vertices;
          if (dim == 2 && v.size() != 2)
            return "a 2D polygon meter is a segment: give its two end points";
          if (dim == 3 && v.size() < 3)
            return "a polygon needs at least 3 vertices";
          double size = 0;
          for (const auto &x : v)
            size = std::max(size, norm(axpy(x, -1, v[0])));
          if (!(size > 0))
            return "its vertices coincide";
          if (dim == 3)
            {
              Vec       mean;
              const Vec area = vector_area(v, mean);
              if (!(norm(area) > 1e-12 * size * size))
                return "its vertices enclose no area";
              const Vec n = scaled(area, 1.0 / norm(area));
              for (const auto &x : v)
                if (std::abs(dot(axpy(x, -1, mean), n)) > 1e-9 * size)
                  return "its vertices are not in one plane";
            }
          extreme = v;
        }
      for (const auto &x : extreme)
        for (unsigned int d = 0; d < dim; ++d)
          {
            const double slack = 1e-12 * (upper[d] - lower[d]);
            if (x[d] < lower[d] - slack || x[d] > upper[d] + slack)
              {
                std::ostringstream s;
                s << "it reaches "
                  << "xyz"[d] << " = " << x[d] << ", outside the box ["
                  << lower[d] << ", " << upper[d] << "]";
                return s.str();
              }
          }
      return "";
    }
  } // namespace fluid
} // namespace ifed
