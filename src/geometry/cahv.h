#pragma once
// JPL's CAHV family of camera models, as the missions' PDS labels carry them:
//   CAHV    Yakimovsky & Cunningham 1978: a linear (perspective) camera from four vectors;
//   CAHVOR  Gennery 2001: CAHV plus radial distortion about an optical axis O (coefficients R);
//   CAHVORE Gennery 2006, "Generalized camera calibration including fish-eye lenses": CAHVOR plus
//           an entrance pupil that moves along O with the field angle (coefficients E) and a
//           projection of the field angle set by the type T (1 perspective, 2 fisheye, 3 general
//           with linearity P).
// Points and rays are in the model's reference frame (the frame it is labelled in, e.g. MSL's
// ROVER_NAV_FRAME), not in an optical frame: that is what CameraModel's "camera frame" means for
// these models. Pixel (x, y) = (sample, line), 0-based, (0, 0) the centre of the first pixel.
#include <Eigen/Core>
#include <map>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "geometry/camera.h"
#include "geometry/transform.h"

namespace rovernav {

enum class CahvModelType { kCahv, kCahvor, kCahvore };

// CAHVORE's T (Gennery 2006, section 3): the field angle's projection before radial distortion.
enum class CahvoreType { kPerspective = 1, kFisheye = 2, kGeneral = 3 };

// "CAHV", "CAHVOR", "CAHVORE" (the labels' MODEL_TYPE).
std::string ToString(CahvModelType type);

// The labelled vectors of one model, as they are labelled (nothing normalised).
struct CahvModel {
  CahvModelType type = CahvModelType::kCahv;
  int width = 0;   // image size the model applies to, px
  int height = 0;
  Eigen::Vector3d C = Eigen::Vector3d::Zero();   // projection centre, metres
  Eigen::Vector3d A = Eigen::Vector3d::UnitZ();  // unit normal of the image plane, forward
  Eigen::Vector3d H = Eigen::Vector3d::Zero();   // hs * H' + hc * A, px
  Eigen::Vector3d V = Eigen::Vector3d::Zero();   // vs * V' + vc * A, px
  Eigen::Vector3d O = Eigen::Vector3d::UnitZ();  // unit axis of the radial distortion (CAHVOR/E)
  Eigen::Vector3d R = Eigen::Vector3d::Zero();   // radial distortion r0, r1, r2 (CAHVOR/E)
  Eigen::Vector3d E = Eigen::Vector3d::Zero();   // entrance-pupil shift e0, e1, e2, metres (CAHVORE)
  CahvoreType cahvore_type = CahvoreType::kPerspective;  // T
  double linearity = 1.0;                                // P, used by type 3 only

  // Empty when usable; otherwise names the vector that is wrong (not finite, A or O not of unit
  // length, H or V parallel to A, H' parallel to V', O pointing away from A, bad T).
  std::string Validate() const;
  // The linearity the projection uses: 1 for CAHV, CAHVOR and type 1, 0 for type 2, P for type 3.
  double EffectiveLinearity() const;
};

// The internal parameters Yakimovsky & Cunningham derive from H and V.
struct CahvInternals {
  double hs = 0, hc = 0, vs = 0, vc = 0;  // px: focal lengths (scales) and principal point
  Eigen::Vector3d H_prime = Eigen::Vector3d::UnitX();  // unit image-plane axes
  Eigen::Vector3d V_prime = Eigen::Vector3d::UnitY();
};
CahvInternals InternalsOf(const CahvModel& model);

// The same camera in another frame: p_new = T_new_old * p_old (C moves; A, H, V, O rotate).
CahvModel TransformCahvModel(const CahvModel& model, const Rigid3d& T_new_old);

// An optical frame for the model: origin C, z = A, x = H', y = A x H' (x right, y down, z forward).
Rigid3d CameraFrameOf(const CahvModel& model);  // T_reference_camera

class CahvCamera final : public CameraModel {
 public:
  explicit CahvCamera(const CahvModel& model);  // throws InputError when !model.Validate().empty()

  int width() const override { return model_.width; }
  int height() const override { return model_.height; }
  // nullopt behind the camera (the distorted point's depth along A <= 0), beyond CAHVORE's valid
  // field angle (|P| * theta >= 90 degrees), or where the pupil iteration does not converge.
  std::optional<Eigen::Vector2d> Project(const Eigen::Vector3d& p_reference) const override;
  Eigen::Vector3d Unproject(const Eigen::Vector2d& pixel) const override;
  PixelRay Ray(const Eigen::Vector2d& pixel) const override;
  std::optional<Eigen::Matrix<double, 2, 3>> ProjectJacobian(const Eigen::Vector3d& p_reference) const override;
  PixelRayJacobian RayJacobian(const Eigen::Vector2d& pixel) const override;
  std::string Describe() const override;

  const CahvModel& model() const { return model_; }  // as given, but O normalised

 private:
  CahvModel model_;
  double linearity_;
};

// The factory the label readers call. type: "CAHV", "CAHVOR" or "CAHVORE" (any case). vectors by
// the labels' names: C, A, H, V (3 each); O, R (3, CAHVOR and CAHVORE); E (3), T (1), P (1,
// required for T = 3) for CAHVORE. Throws InputError naming the vector that is missing, has the
// wrong number of components, is not expected for the type, or is degenerate.
CahvModel MakeCahvModel(const std::string& type, const std::map<std::string, std::vector<double>>& vectors,
                        int width, int height);
// The model as MakeCahvModel's vectors by name ({"C": [x, y, z], ..., "T": [3], "P": [0.37]}), and
// back: MakeCahvModel(ToString(m.type), CahvModelVectors(m), m.width, m.height) gives m again.
std::map<std::string, std::vector<double>> CahvModelVectors(const CahvModel& model);
// {"model": "CAHVORE", "width": W, "height": H, "C": [x, y, z], ..., "T": 3, "P": 0.3}: the vectors
// by name, T and P as numbers (a traverse manifest's CAHV-family camera, camera_rigs' model_json).
nlohmann::json CahvModelToJson(const CahvModel& model);
// Throws InputError naming the key that is missing, malformed or unexpected.
CahvModel CahvModelFromJson(const nlohmann::json& object);

std::unique_ptr<CameraModel> MakeCahvCamera(const std::string& type,
                                            const std::map<std::string, std::vector<double>>& vectors, int width,
                                            int height);

}  // namespace rovernav
