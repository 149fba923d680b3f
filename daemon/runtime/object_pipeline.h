#ifndef SEEKMAP_DAEMON_RUNTIME_OBJECT_PIPELINE_H_
#define SEEKMAP_DAEMON_RUNTIME_OBJECT_PIPELINE_H_

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/vision/rfch.h"
#include "core/vision/rfch_detector.h"
#include "core/vision/shape_score.h"
#include "core/vision/sift_verifier.h"
#include "core/vision/teaching.h"
#include "opencv2/core.hpp"

namespace seekmap::runtime {

// The daemon's object pipeline between encoded images (API bytes) and the
// pure core/vision library: decoding and size checks, teaching (segmentation,
// RFCH models at several scales, SIFT keypoints, thumbnail) and detection
// with optional SIFT verification. The stored model format is
// daemon/convert/object_model.h's. No store access and no threads of its own beyond
// `detect_threads`; the API handlers call it on their own thread.
//
// Defaults: the evaluation's `rfch+` (docs/vision-eval.md: KO8 plain 62.5 %,
// mosaic 55.5 %, against the seed's 46.4 / 38.5 %): models on the 6d and 9d
// descriptor sets whose votes, each divided by the model's vote on its own
// training image, are averaged; windows of half the object's shorter side;
// alpha 2; bins weighted by the scene's own contrast; model descriptors on
// the photo. ObjectPipelineOptions::Seed() gives the seed's method.
struct ObjectPipelineOptions {
  // The seed's method (docs/vision-eval.md's `rfch`): 6d descriptors, the
  // seed's K-means, window and similarity, no shape re-ranking.
  static ObjectPipelineOptions Seed();
  // Images are scaled to this width before training and detection (the
  // evaluation protocol's 320 for 640 x 480 cameras); a training image is
  // scaled by the same factor as the scenes of the same camera.
  int detection_width_px = 320;
  // Descriptor sets (vision::ParseDescriptorSet names) joined by '+'.
  std::string descriptors = "6d+9d";
  // K-means alpha 2 (seed 1.5); descriptors on the photo, not on the masked
  // black-background image.
  vision::RfchOptions rfch = [] {
    vision::RfchOptions o;
    o.kmeans.alpha = 2.0;
    o.black_background = false;
    return o;
  }();
  // Windows of half the object's shorter side; bins weighted by the scene's
  // own contrast.
  vision::DetectorOptions detector = [] {
    vision::DetectorOptions o;
    o.window_object_fraction = 0.5;
    o.scene_ratio = vision::SceneWeighting::kContrast;
    return o;
  }();
  // Scales of the training image (after the detection scaling) a model is
  // trained at; detection takes the best over them.
  std::vector<double> train_scales = {1.0};
  vision::TeachingOptions teaching;
  vision::SiftVerifierOptions sift;
  // The strongest hypothesis is re-ranked by edge shape (objects with a
  // shape model; docs/vision-eval.md); off in Seed().
  bool shape_rerank = true;
  vision::ShapeRerankOptions rerank;
  // Longest side of a thumbnail, pixels.
  int thumbnail_px = 128;
  // Threads one DetectObjects call may use.
  int detect_threads = 2;

  // OK, or InvalidArgument naming the first bad field's path
  // ("rfch.kmeans.alpha: ...").
  absl::Status Validate() const;
};

// Decodes PNG/JPEG bytes into BGR 8UC3. InvalidArgument naming `field` for
// empty, undecodable, too small (< 64 x 48) or too large (> 4096 per side).
absl::StatusOr<cv::Mat> DecodeImage(const std::string& bytes, const std::string& field);
// Decodes a mask (any depth/channels; non-zero = object) into 8UC1 0/255.
absl::StatusOr<cv::Mat> DecodeMask(const std::string& bytes, const std::string& field);

// What teaching learns of an object (stored as seekmap.v1.StoredObjectModel
// by daemon/convert/object_model.h).
struct ObjectModelData {
  // Images are scaled to this width before detection.
  int detection_width_px = 320;
  int taught_width = 0;
  int taught_height = 0;
  struct Rfch {
    // The training image's scale (after the detection scaling).
    double train_scale = 1.0;
    vision::ObjectModel model;
  };
  // One model per training scale and descriptor set.
  std::vector<Rfch> rfch;
  std::optional<vision::ShapeModel> shape;  // none: too few edges
  std::optional<vision::SiftModel> sift;    // none: untextured
};

struct TaughtObject {
  vision::TeachingResult segmentation;
  // Absent for a dry run.
  std::optional<ObjectModelData> model;
  std::string thumbnail_png;
  std::string mask_png;
  int clusters = 0;
  int sift_keypoints = 0;
};

// Teaches `name` from the encoded images: background + object (image
// differencing) or object + mask. With dry_run only the segmentation, mask
// and thumbnail are produced. Errors are InvalidArgument naming the field.
absl::StatusOr<TaughtObject> TeachObject(const std::string& name, const std::string& object_image,
                                         const std::string& background_image,
                                         const std::string& mask_png, bool dry_run,
                                         const ObjectPipelineOptions& options);

// A stored object ready for detection.
struct LoadedObject {
  uint64_t object_id = 0;
  std::string name;
  // Models grouped by training scale; within a group one per descriptor set.
  std::vector<std::vector<vision::ObjectModel>> rfch;
  std::optional<vision::SiftModel> sift;
  std::optional<vision::ShapeModel> shape;
  int detection_width_px = 320;
};

// The detection form of a taught object (models grouped by training scale).
LoadedObject LoadObject(uint64_t object_id, const std::string& name, ObjectModelData model);

struct ObjectDetectionResult {
  uint64_t object_id = 0;
  std::string name;
  // Pixels of the image given to Detect.
  vision::Hypothesis strongest;
  std::vector<vision::Hypothesis> hypotheses;  // strongest first
  double threshold = 0;
  bool verified = false;
  int sift_matches = 0;
  double verified_x = 0, verified_y = 0;
  std::string vote_matrix_png;  // when asked for
};

// Detects `objects` in the decoded BGR image. `verify` runs SIFT on a region
// of twice the strongest window around it (the API image stands in for the
// zoomed view the search task takes with the pan-tilt-zoom camera).
absl::StatusOr<std::vector<ObjectDetectionResult>> DetectObjects(
    const cv::Mat& image, const std::vector<LoadedObject>& objects, bool verify,
    size_t max_hypotheses, bool vote_matrix, const ObjectPipelineOptions& options);

// For the search: per object the `count` strongest local maxima of its
// votes whatever their score (seen from another bearing and on other
// backgrounds an object rarely reaches the seed's threshold; SIFT in the
// zoomed view decides), at least a window apart, strongest first, in
// `hypotheses`; `strongest` as for DetectObjects.
absl::StatusOr<std::vector<ObjectDetectionResult>> DetectCandidates(
    const cv::Mat& image, const std::vector<LoadedObject>& objects, size_t count,
    const ObjectPipelineOptions& options);

// How the search decides whether a zoomed view shows a candidate's object.
// RFCH's vote and the edge shape together, measured on views of the
// simulated flat (docs/search.md): SIFT alone recognises few of the weakly
// textured KO8 objects seen from another bearing, and its chance matches on
// textured walls pass its count.
struct CandidateCheckOptions {
  // The view is searched with the model at these multiples of its
  // detection width (the object 1 to 2 times as large as taught), which
  // covers the error of the range the zoom was chosen from. The score is
  // the mean over them.
  std::vector<double> scales = {1.0, 1.5, 2.0};
  // Per scale: the strongest window's normalised vote plus this weight
  // times the edge-shape score there (at the model's own width).
  double shape_weight = 0.5;
  // Recognised at this mean score, or at sift_score when SIFT (with its
  // geometric check) also recognises it there. Measured on candidates of
  // the simulated flat (candidate_check_sim_test, docs/search.md): at 0.6,
  // 72-73 % of the candidates whose zoomed view shows the object, 2 of 549
  // others.
  double score = 0.6;
  double sift_score = 0.5;

  // OK, or InvalidArgument naming the field.
  absl::Status Validate() const;
};

struct CandidateCheck {
  bool recognised = false;
  double score = 0.0;       // mean over the scales
  double x = 0.0, y = 0.0;  // the best scale's strongest window, image pixels
  double scale = 1.0;       // the best scale (the object that much larger than taught)
  int sift_matches = 0;     // best over the scales
  bool sift_recognised = false;
};

// Checks a zoomed view (BGR) for `object`. InvalidArgument for an empty image.
absl::StatusOr<CandidateCheck> CheckCandidate(const cv::Mat& view, const LoadedObject& object,
                                              const CandidateCheckOptions& check,
                                              const ObjectPipelineOptions& options);

}  // namespace seekmap::runtime

#endif  // SEEKMAP_DAEMON_RUNTIME_OBJECT_PIPELINE_H_
