#pragma once
// The odd link nonlinearities ψ of DESIGN.md §2. Each is written so that ψ(-u) == -ψ(u) holds
// bit for bit: that is what makes `node` and `edge` accounting identical without noise.
#include <algorithm>
#include <cmath>

namespace pevsched {

inline double Sgn(double u) { return (u > 0.0) - (u < 0.0); }

// sgn^μ(u) = u·|u|^(μ−1) = sgn(u)·|u|^μ.
inline double SignedPower(double u, double mu) {
  return std::copysign(std::pow(std::fabs(u), mu), u) * (u != 0.0);
}

struct SignPsi {
  double operator()(double u) const { return Sgn(u); }
};

// sgn(u) + sgn^μ1(u) + sgn^μ2(u). The μ2 > 1 term amplifies large mismatches and outliers, so
// its argument is clipped to |u| <= clip: explicit Euler then stays stable for any start.
struct AccelSignPsi {
  double mu1 = 0.4;
  double mu2 = 2.0;
  double clip = 1.0;
  double operator()(double u) const {
    const double a = std::fabs(u);
    const double high = std::min(a, clip);
    const double mag = 1.0 + std::pow(a, mu1) + (mu2 == 2.0 ? high * high : std::pow(high, mu2));
    return std::copysign(mag, u) * (u != 0.0);
  }
};

struct LinearPsi {
  double operator()(double u) const { return u; }
};

struct FiniteTimePsi {
  double mu = 0.5;
  double operator()(double u) const {
    return mu == 0.5 ? std::copysign(std::sqrt(std::fabs(u)), u) * (u != 0.0)
                     : SignedPower(u, mu);
  }
};

struct SaturatedPsi {
  double kappa = 1.0;
  double operator()(double u) const { return std::clamp(u, -kappa, kappa); }
};

}  // namespace pevsched
