#include "geometry/cahv.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "core/error.h"

namespace rovernav {
namespace {

using Matrix23d = Eigen::Matrix<double, 2, 3>;
using Matrix32d = Eigen::Matrix<double, 3, 2>;

constexpr double kUnitTolerance = 1e-3;   // labels print A and O to ~6 digits
constexpr double kLinearityEpsilon = 1e-15;
constexpr int kMaxIterations = 100;
// Newton's steps end below these: far under the 1e-10 the inverse must reach (JPL's cmod uses 1e-8).
constexpr double kThetaToleranceRad = 1e-14;
constexpr double kChiTolerance = 1e-15;

bool Finite(const Eigen::Vector3d& v) { return v.allFinite(); }

std::string FormatVector(const Eigen::Vector3d& v) {
  std::ostringstream out;
  out.precision(10);
  out << "(" << v.x() << "," << v.y() << "," << v.z() << ")";
  return out.str();
}

// Yakimovsky & Cunningham 1978: a point q relative to C images at (q.H / q.A, q.V / q.A).
bool CahvPixel(const CahvModel& m, const Eigen::Vector3d& q, Eigen::Vector2d* pixel, Matrix23d* J_pixel_q) {
  const double alpha = q.dot(m.A);
  if (!(alpha > 0)) return false;
  const double x = q.dot(m.H) / alpha, y = q.dot(m.V) / alpha;
  if (!std::isfinite(x) || !std::isfinite(y)) return false;
  *pixel = {x, y};
  if (J_pixel_q) {
    J_pixel_q->row(0) = (m.H - x * m.A).transpose() / alpha;
    J_pixel_q->row(1) = (m.V - y * m.A).transpose() / alpha;
  }
  return true;
}

// The CAHV ray of a pixel: the intersection of the planes (V - yA).q = 0 and (H - xA).q = 0,
// signed to point forward (along A). J: its derivative with respect to (x, y).
Eigen::Vector3d CahvDirection(const CahvModel& m, const Eigen::Vector2d& pixel, Matrix32d* J) {
  const Eigen::Vector3d f = m.V - pixel.y() * m.A, g = m.H - pixel.x() * m.A;
  Eigen::Vector3d raw = f.cross(g);
  const double sign = raw.dot(m.A) < 0 ? -1.0 : 1.0;
  raw *= sign;
  const double norm = raw.norm();
  const Eigen::Vector3d w = raw / norm;
  if (J) {
    Matrix32d d_raw;
    d_raw.col(0) = sign * f.cross(-m.A);
    d_raw.col(1) = sign * (-m.A).cross(g);
    *J = (Eigen::Matrix3d::Identity() - w * w.transpose()) * d_raw / norm;
  }
  return w;
}

// Gennery 2006: the projection of the field angle theta before radial distortion, chi(theta), and
// its inverse. Linearity 1 is perspective (chi = tan theta), 0 fisheye (chi = theta).
double ChiOfTheta(double linearity, double theta, double* dchi_dtheta) {
  if (linearity > kLinearityEpsilon) {
    const double chi = std::tan(linearity * theta) / linearity;
    *dchi_dtheta = 1 + (linearity * chi) * (linearity * chi);
    return chi;
  }
  if (linearity < -kLinearityEpsilon) {
    *dchi_dtheta = std::cos(linearity * theta);
    return std::sin(linearity * theta) / linearity;
  }
  *dchi_dtheta = 1;
  return theta;
}

std::optional<double> ThetaOfChi(double linearity, double chi, double* dtheta_dchi) {
  const double l_chi = linearity * chi;
  if (linearity > kLinearityEpsilon) {
    *dtheta_dchi = 1 / (1 + l_chi * l_chi);
    return std::atan(l_chi) / linearity;
  }
  if (linearity < -kLinearityEpsilon) {
    if (!(std::abs(l_chi) < 1)) return std::nullopt;
    *dtheta_dchi = 1 / std::sqrt(1 - l_chi * l_chi);
    return std::asin(l_chi) / linearity;
  }
  *dtheta_dchi = 1;
  return chi;
}

// Gennery 2006: the entrance pupil sits at C + delta(theta) O, delta = (theta / sin theta - 1) e(theta),
// e(theta) = e0 + e1 theta^2 + e2 theta^4.
double PupilShiftM(const Eigen::Vector3d& E, double theta, double* ddelta_dtheta) {
  const double t2 = theta * theta;
  const double e = E[0] + t2 * (E[1] + t2 * E[2]);
  const double de = theta * (2 * E[1] + 4 * E[2] * t2);
  double g, dg;  // theta / sin(theta) - 1 and its derivative; series near 0 where they cancel
  if (std::abs(theta) < 1e-4) {
    g = t2 / 6 + 7 * t2 * t2 / 360;
    dg = theta / 3 + 7 * theta * t2 / 90;
  } else {
    const double s = std::sin(theta);
    g = theta / s - 1;
    dg = (s - theta * std::cos(theta)) / (s * s);
  }
  *ddelta_dtheta = dg * e + g * de;
  return g * e;
}

double Mu(const Eigen::Vector3d& R, double chi, double* dmu_dchi) {
  const double chi2 = chi * chi;
  *dmu_dchi = chi * (2 * R[1] + 4 * R[2] * chi2);
  return R[0] + chi2 * (R[1] + R[2] * chi2);
}

// CAHVOR (Gennery 2001) and CAHVORE (Gennery 2006): the point p' - C whose CAHV projection is the
// pixel of p, and its derivative with respect to p. CAHVOR is the case E = 0, linearity 1, where
// theta = atan(lambda / zeta) exactly and q = (p - C) + mu(tau) lambda.
bool DistortedPoint(const CahvModel& m, const Eigen::Vector3d& O, double linearity, const Eigen::Vector3d& p,
                    Eigen::Vector3d* q, Eigen::Matrix3d* J_q_p) {
  const Eigen::Vector3d X = p - m.C;
  const double zeta = X.dot(O);
  const Eigen::Vector3d lambda_vec = X - zeta * O;
  const double lambda = lambda_vec.norm();
  const Eigen::Matrix3d P_perp = Eigen::Matrix3d::Identity() - O * O.transpose();
  if (!(lambda > 1e-12 * X.norm())) {  // on the axis: the limit theta -> 0 of the general case
    if (!(zeta > 0)) return false;
    *q = zeta * O + (1 + m.R[0]) * lambda_vec;
    if (J_q_p) *J_q_p = O * O.transpose() + (1 + m.R[0]) * P_perp;
    return true;
  }
  // Gennery 2006: theta makes the ray from the moved pupil C + delta O to p meet p, i.e.
  // F(theta) = zeta sin - lambda cos - (theta - sin) e(theta) = 0. Newton from the pinhole angle.
  double theta = std::atan2(lambda, zeta);
  double dF = 0;
  bool converged = false;
  for (int iteration = 0; iteration < kMaxIterations; ++iteration) {
    const double s = std::sin(theta), c = std::cos(theta), t2 = theta * theta;
    const double e = m.E[0] + t2 * (m.E[1] + t2 * m.E[2]);
    const double de = theta * (2 * m.E[1] + 4 * m.E[2] * t2);
    const double F = zeta * s - lambda * c - (theta - s) * e;
    dF = zeta * c + lambda * s - (1 - c) * e - (theta - s) * de;
    if (!(std::abs(dF) > 0) || !std::isfinite(F)) return false;
    const double step = F / dF;
    theta -= step;
    if (std::abs(step) <= kThetaToleranceRad) {
      converged = true;
      break;
    }
  }
  if (!converged || !(theta > 0) || !(theta * std::abs(linearity) < M_PI / 2)) return false;

  double dchi_dtheta = 0;
  const double chi = ChiOfTheta(linearity, theta, &dchi_dtheta);
  if (!(chi > 0)) return false;
  double dmu_dchi = 0;
  const double mu = Mu(m.R, chi, &dmu_dchi);
  const double zeta_prime = lambda / chi;
  *q = zeta_prime * O + (1 + mu) * lambda_vec;
  if (J_q_p) {
    const double s = std::sin(theta), c = std::cos(theta), t2 = theta * theta;
    const double e = m.E[0] + t2 * (m.E[1] + t2 * m.E[2]);
    const double de = theta * (2 * m.E[1] + 4 * m.E[2] * t2);
    dF = zeta * c + lambda * s - (1 - c) * e - (theta - s) * de;
    const Eigen::RowVector3d u = (lambda_vec / lambda).transpose();
    const Eigen::RowVector3d d_lambda = u * P_perp;
    const Eigen::RowVector3d d_theta = (c * d_lambda - s * O.transpose()) / dF;  // implicit F = 0
    const Eigen::RowVector3d d_chi = dchi_dtheta * d_theta;
    const Eigen::RowVector3d d_zeta_prime = d_lambda / chi - lambda / (chi * chi) * d_chi;
    *J_q_p = O * d_zeta_prime + lambda_vec * (dmu_dchi * d_chi) + (1 + mu) * P_perp;
  }
  return true;
}

}  // namespace

std::string ToString(CahvModelType type) {
  switch (type) {
    case CahvModelType::kCahv: return "CAHV";
    case CahvModelType::kCahvor: return "CAHVOR";
    case CahvModelType::kCahvore: return "CAHVORE";
  }
  return "unknown";
}

std::string CahvModel::Validate() const {
  if (width <= 0 || height <= 0) {
    return "image size must be positive, got " + std::to_string(width) + "x" + std::to_string(height);
  }
  const bool distorted = type != CahvModelType::kCahv;
  const std::vector<std::pair<const char*, const Eigen::Vector3d*>> used = [&] {
    std::vector<std::pair<const char*, const Eigen::Vector3d*>> v{{"C", &C}, {"A", &A}, {"H", &H}, {"V", &V}};
    if (distorted) v.insert(v.end(), {{"O", &O}, {"R", &R}});
    if (type == CahvModelType::kCahvore) v.push_back({"E", &E});
    return v;
  }();
  for (const auto& [name, vector] : used) {
    if (!Finite(*vector)) return std::string("vector ") + name + " contains NaN or infinity";
  }
  if (std::abs(A.norm() - 1) > kUnitTolerance) {
    return "vector A must have unit length, |A| = " + std::to_string(A.norm());
  }
  if (!(A.cross(H).norm() > 1e-6 * H.norm())) return "vector H is zero or parallel to A";
  if (!(A.cross(V).norm() > 1e-6 * V.norm())) return "vector V is zero or parallel to A";
  const CahvInternals in = InternalsOf(*this);
  if (!(in.H_prime.cross(in.V_prime).norm() > 1e-3)) return "vectors H and V give parallel image axes";
  if (distorted) {
    if (std::abs(O.norm() - 1) > kUnitTolerance) {
      return "vector O must have unit length, |O| = " + std::to_string(O.norm());
    }
    if (!(O.dot(A) > 0)) return "vector O points away from A";
  }
  if (type == CahvModelType::kCahvore) {
    const int t = static_cast<int>(cahvore_type);
    if (t < 1 || t > 3) return "T must be 1, 2 or 3, got " + std::to_string(t);
    if (cahvore_type == CahvoreType::kGeneral && !std::isfinite(linearity)) return "P is not finite";
  }
  return {};
}

double CahvModel::EffectiveLinearity() const {
  if (type != CahvModelType::kCahvore) return 1.0;
  switch (cahvore_type) {
    case CahvoreType::kPerspective: return 1.0;
    case CahvoreType::kFisheye: return 0.0;
    case CahvoreType::kGeneral: return linearity;
  }
  return 1.0;
}

CahvInternals InternalsOf(const CahvModel& m) {
  CahvInternals in;
  in.hc = m.A.dot(m.H);
  in.vc = m.A.dot(m.V);
  in.hs = m.A.cross(m.H).norm();
  in.vs = m.A.cross(m.V).norm();
  in.H_prime = (m.H - in.hc * m.A) / in.hs;
  in.V_prime = (m.V - in.vc * m.A) / in.vs;
  return in;
}

CahvModel TransformCahvModel(const CahvModel& model, const Rigid3d& T_new_old) {
  CahvModel out = model;
  const Eigen::Matrix3d R = T_new_old.linear();
  out.C = T_new_old * model.C;
  out.A = R * model.A;
  out.H = R * model.H;
  out.V = R * model.V;
  out.O = R * model.O;
  return out;
}

Rigid3d CameraFrameOf(const CahvModel& model) {
  const Eigen::Vector3d z = model.A.normalized();
  const Eigen::Vector3d x = (model.H - model.H.dot(z) * z).normalized();
  Rigid3d T_reference_camera = Rigid3d::Identity();
  T_reference_camera.linear().col(0) = x;
  T_reference_camera.linear().col(1) = z.cross(x);
  T_reference_camera.linear().col(2) = z;
  T_reference_camera.translation() = model.C;
  return T_reference_camera;
}

CahvCamera::CahvCamera(const CahvModel& model) : model_(model) {
  const std::string problem = model.Validate();
  if (!problem.empty()) throw InputError(ToString(model.type) + " camera: " + problem);
  // O is used normalised: the labels print it to ~6 digits, and the distortion is defined about a unit axis.
  model_.O.normalize();
  linearity_ = model_.EffectiveLinearity();
}

std::optional<Eigen::Vector2d> CahvCamera::Project(const Eigen::Vector3d& p_reference) const {
  Eigen::Vector3d q = p_reference - model_.C;
  if (model_.type != CahvModelType::kCahv &&
      !DistortedPoint(model_, model_.O, linearity_, p_reference, &q, nullptr)) {
    return std::nullopt;
  }
  Eigen::Vector2d pixel;
  if (!CahvPixel(model_, q, &pixel, nullptr)) return std::nullopt;
  return pixel;
}

std::optional<Eigen::Matrix<double, 2, 3>> CahvCamera::ProjectJacobian(const Eigen::Vector3d& p_reference) const {
  Eigen::Vector3d q = p_reference - model_.C;
  Eigen::Matrix3d J_q_p = Eigen::Matrix3d::Identity();
  if (model_.type != CahvModelType::kCahv &&
      !DistortedPoint(model_, model_.O, linearity_, p_reference, &q, &J_q_p)) {
    return std::nullopt;
  }
  Eigen::Vector2d pixel;
  Matrix23d J_pixel_q;
  if (!CahvPixel(model_, q, &pixel, &J_pixel_q)) return std::nullopt;
  return Matrix23d(J_pixel_q * J_q_p);
}

Eigen::Vector3d CahvCamera::Unproject(const Eigen::Vector2d& pixel) const { return Ray(pixel).direction; }

namespace {

// CAHVOR / CAHVORE pixel -> ray (Gennery 2001, 2006): the CAHV ray w is the direction of the
// distorted point; undo the radial distortion chi (1 + mu(chi)) = chi' by Newton, turn chi into
// the field angle theta, and move the origin to the entrance pupil at theta.
PixelRay DistortedRay(const CahvModel& m, const Eigen::Vector3d& O, double linearity, const Eigen::Vector2d& pixel,
                      PixelRayJacobian* J) {
  Matrix32d J_w;
  const Eigen::Vector3d w = CahvDirection(m, pixel, J ? &J_w : nullptr);
  const double omega = w.dot(O);
  const Eigen::Vector3d lambda_vec = w - omega * O;
  const double lambda = lambda_vec.norm();
  const Eigen::Matrix3d P_perp = Eigen::Matrix3d::Identity() - O * O.transpose();
  PixelRay ray{m.C, w};
  if (!(omega > 0)) return ray;  // 90 degrees or more from O before distortion: no lens images it
  if (!(lambda > 1e-15)) {       // on the axis: the limit chi -> 0
    ray.direction = O;
    if (J) {
      J->d_origin_d_pixel.setZero();
      J->d_direction_d_pixel = P_perp * J_w / (omega * (1 + m.R[0]));
    }
    return ray;
  }
  const double chi_prime = lambda / omega;
  double chi = chi_prime, d_poly = 1;
  for (int iteration = 0; iteration < kMaxIterations; ++iteration) {
    const double chi2 = chi * chi;
    const double poly = chi * (1 + m.R[0] + chi2 * (m.R[1] + m.R[2] * chi2)) - chi_prime;
    d_poly = 1 + m.R[0] + chi2 * (3 * m.R[1] + 5 * m.R[2] * chi2);
    if (!(d_poly > 0)) break;  // past the distortion's fold: outside any real image
    const double step = poly / d_poly;
    chi -= step;
    if (std::abs(step) <= kChiTolerance * std::max(1.0, chi)) break;
  }
  double dtheta_dchi = 1;
  const std::optional<double> theta_or = ThetaOfChi(linearity, chi, &dtheta_dchi);
  if (!theta_or) return ray;
  const double theta = *theta_or;
  const Eigen::Vector3d u = lambda_vec / lambda;
  const double s = std::sin(theta), c = std::cos(theta);
  double ddelta_dtheta = 0;
  const double delta_m = PupilShiftM(m.E, theta, &ddelta_dtheta);
  ray.direction = s * u + c * O;
  ray.origin = m.C + delta_m * O;
  if (J) {
    const Eigen::RowVector2d d_omega = O.transpose() * J_w;
    const Matrix32d d_lambda_vec = P_perp * J_w;
    const Eigen::RowVector2d d_lambda = u.transpose() * d_lambda_vec;
    const Eigen::RowVector2d d_chi_prime = (d_lambda * omega - lambda * d_omega) / (omega * omega);
    const Eigen::RowVector2d d_theta = dtheta_dchi / d_poly * d_chi_prime;
    const Matrix32d d_u = (Eigen::Matrix3d::Identity() - u * u.transpose()) * d_lambda_vec / lambda;
    J->d_direction_d_pixel = (c * u - s * O) * d_theta + s * d_u;
    J->d_origin_d_pixel = O * (ddelta_dtheta * d_theta);
  }
  return ray;
}

}  // namespace

PixelRay CahvCamera::Ray(const Eigen::Vector2d& pixel) const {
  if (model_.type == CahvModelType::kCahv) return {model_.C, CahvDirection(model_, pixel, nullptr)};
  return DistortedRay(model_, model_.O, linearity_, pixel, nullptr);
}

PixelRayJacobian CahvCamera::RayJacobian(const Eigen::Vector2d& pixel) const {
  PixelRayJacobian J;
  if (model_.type == CahvModelType::kCahv) {
    CahvDirection(model_, pixel, &J.d_direction_d_pixel);
    return J;
  }
  DistortedRay(model_, model_.O, linearity_, pixel, &J);
  return J;
}

std::string CahvCamera::Describe() const {
  std::ostringstream out;
  out.precision(10);
  out << ToString(model_.type) << " " << model_.width << "x" << model_.height << " C=" << FormatVector(model_.C)
      << " A=" << FormatVector(model_.A) << " H=" << FormatVector(model_.H) << " V=" << FormatVector(model_.V);
  if (model_.type != CahvModelType::kCahv) {
    out << " O=" << FormatVector(model_.O) << " R=" << FormatVector(model_.R);
  }
  if (model_.type == CahvModelType::kCahvore) {
    out << " E=" << FormatVector(model_.E) << " T=" << static_cast<int>(model_.cahvore_type)
        << " P=" << model_.linearity;
  }
  return out.str();
}

CahvModel MakeCahvModel(const std::string& type, const std::map<std::string, std::vector<double>>& vectors,
                        int width, int height) {
  std::string upper = type;
  std::transform(upper.begin(), upper.end(), upper.begin(), [](unsigned char ch) { return std::toupper(ch); });
  CahvModel model;
  std::set<std::string> allowed{"C", "A", "H", "V"};
  if (upper == "CAHV") {
    model.type = CahvModelType::kCahv;
  } else if (upper == "CAHVOR") {
    model.type = CahvModelType::kCahvor;
    allowed.insert({"O", "R"});
  } else if (upper == "CAHVORE") {
    model.type = CahvModelType::kCahvore;
    allowed.insert({"O", "R", "E", "T", "P"});
  } else {
    throw InputError("unknown camera model type '" + type + "' (expected CAHV, CAHVOR or CAHVORE)");
  }
  const std::string what = upper + " model: ";
  for (const auto& [name, values] : vectors) {
    if (!allowed.count(name)) throw InputError(what + "unexpected vector " + name);
  }
  auto get = [&](const std::string& name, std::size_t components, bool required) -> const std::vector<double>* {
    const auto it = vectors.find(name);
    if (it == vectors.end()) {
      if (required) throw InputError(what + "vector " + name + " is missing");
      return nullptr;
    }
    if (it->second.size() != components) {
      throw InputError(what + "vector " + name + " has " + std::to_string(it->second.size()) +
                       " components, expected " + std::to_string(components));
    }
    return &it->second;
  };
  auto vec3 = [&](const std::string& name) {
    const std::vector<double>& v = *get(name, 3, true);
    return Eigen::Vector3d(v[0], v[1], v[2]);
  };
  model.width = width;
  model.height = height;
  model.C = vec3("C");
  model.A = vec3("A");
  model.H = vec3("H");
  model.V = vec3("V");
  if (model.type != CahvModelType::kCahv) {
    model.O = vec3("O");
    model.R = vec3("R");
  } else {
    model.O = model.A;
  }
  if (model.type == CahvModelType::kCahvore) {
    model.E = vec3("E");
    const double t = (*get("T", 1, true))[0];
    if (t != 1 && t != 2 && t != 3) throw InputError(what + "T must be 1, 2 or 3, got " + std::to_string(t));
    model.cahvore_type = static_cast<CahvoreType>(static_cast<int>(t));
    const std::vector<double>* p = get("P", 1, model.cahvore_type == CahvoreType::kGeneral);
    model.linearity = p ? (*p)[0] : 1.0;
  }
  const std::string problem = model.Validate();
  if (!problem.empty()) throw InputError(what + problem);
  return model;
}

std::map<std::string, std::vector<double>> CahvModelVectors(const CahvModel& model) {
  auto v = [](const Eigen::Vector3d& x) { return std::vector<double>{x.x(), x.y(), x.z()}; };
  std::map<std::string, std::vector<double>> vectors{{"C", v(model.C)}, {"A", v(model.A)}, {"H", v(model.H)},
                                                     {"V", v(model.V)}};
  if (model.type == CahvModelType::kCahv) return vectors;
  vectors["O"] = v(model.O);
  vectors["R"] = v(model.R);
  if (model.type == CahvModelType::kCahvor) return vectors;
  vectors["E"] = v(model.E);
  vectors["T"] = {static_cast<double>(static_cast<int>(model.cahvore_type))};
  if (model.cahvore_type == CahvoreType::kGeneral) vectors["P"] = {model.linearity};
  return vectors;
}

nlohmann::json CahvModelToJson(const CahvModel& model) {
  nlohmann::json j = {{"model", ToString(model.type)}, {"width", model.width}, {"height", model.height}};
  for (const auto& [name, values] : CahvModelVectors(model)) {
    if (values.size() == 1) {
      j[name] = values[0];
    } else {
      j[name] = values;
    }
  }
  return j;
}

CahvModel CahvModelFromJson(const nlohmann::json& object) {
  if (!object.is_object()) throw InputError("camera model: expected an object");
  auto whole = [&](const char* key) {
    const auto it = object.find(key);
    if (it == object.end()) throw InputError(std::string("camera model: missing field '") + key + "'");
    if (!it->is_number_integer() || it->get<long long>() <= 0 || it->get<long long>() > 1 << 20) {
      throw InputError(std::string("camera model: ") + key + " must be a positive whole number of pixels");
    }
    return static_cast<int>(it->get<long long>());
  };
  const auto type = object.find("model");
  if (type == object.end() || !type->is_string()) throw InputError("camera model: field 'model' must name the type");
  std::map<std::string, std::vector<double>> vectors;
  for (const auto& [key, item] : object.items()) {
    if (key == "model" || key == "width" || key == "height") continue;
    std::vector<double>& values = vectors[key];
    for (const nlohmann::json& number : item.is_array() ? item : nlohmann::json::array({item})) {
      if (!number.is_number() || !std::isfinite(number.get<double>())) {
        throw InputError("camera model: " + key + " must hold finite numbers");
      }
      values.push_back(number.get<double>());
    }
  }
  return MakeCahvModel(type->get<std::string>(), vectors, whole("width"), whole("height"));
}

std::unique_ptr<CameraModel> MakeCahvCamera(const std::string& type,
                                            const std::map<std::string, std::vector<double>>& vectors, int width,
                                            int height) {
  return std::make_unique<CahvCamera>(MakeCahvModel(type, vectors, width, height));
}

}  // namespace rovernav
