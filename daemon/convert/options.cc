#include "daemon/convert/options.h"

#include <chrono>
#include <functional>
#include <memory>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "core/common/check.h"
#include "core/vision/descriptors.h"

namespace seekmap::convert {
namespace {

using google::protobuf::Descriptor;
using google::protobuf::FieldDescriptor;
using google::protobuf::Message;
using google::protobuf::Reflection;

// Binds the members of options struct S to the fields of one proto message
// by name: Apply copies the fields the message sets, Fill sets every field
// from a struct. The names are checked against the descriptor once, when a
// binding is first used (a misspelt name is a programmer error).
template <typename S>
class Binding {
 public:
  using ApplyFn = std::function<void(const Message&, const FieldDescriptor*, S*)>;
  using FillFn = std::function<void(const S&, Message*, const FieldDescriptor*)>;

  Binding& Double(const char* name, double S::*member) {
    return Add(
        name,
        [member](const Message& m, const FieldDescriptor* f, S* s) {
          s->*member = m.GetReflection()->GetDouble(m, f);
        },
        [member](const S& s, Message* m, const FieldDescriptor* f) {
          m->GetReflection()->SetDouble(m, f, s.*member);
        });
  }
  Binding& Int(const char* name, int S::*member) {
    return Add(
        name,
        [member](const Message& m, const FieldDescriptor* f, S* s) {
          s->*member = m.GetReflection()->GetInt32(m, f);
        },
        [member](const S& s, Message* m, const FieldDescriptor* f) {
          m->GetReflection()->SetInt32(m, f, s.*member);
        });
  }
  Binding& UInt64(const char* name, uint64_t S::*member) {
    return Add(
        name,
        [member](const Message& m, const FieldDescriptor* f, S* s) {
          s->*member = m.GetReflection()->GetUInt64(m, f);
        },
        [member](const S& s, Message* m, const FieldDescriptor* f) {
          m->GetReflection()->SetUInt64(m, f, s.*member);
        });
  }
  Binding& Bool(const char* name, bool S::*member) {
    return Add(
        name,
        [member](const Message& m, const FieldDescriptor* f, S* s) {
          s->*member = m.GetReflection()->GetBool(m, f);
        },
        [member](const S& s, Message* m, const FieldDescriptor* f) {
          m->GetReflection()->SetBool(m, f, s.*member);
        });
  }
  // A duration in whole milliseconds (an int32 field).
  Binding& Millis(const char* name, std::chrono::milliseconds S::*member) {
    return Add(
        name,
        [member](const Message& m, const FieldDescriptor* f, S* s) {
          s->*member = std::chrono::milliseconds(m.GetReflection()->GetInt32(m, f));
        },
        [member](const S& s, Message* m, const FieldDescriptor* f) {
          m->GetReflection()->SetInt32(m, f, static_cast<int32_t>((s.*member).count()));
        });
  }
  Binding& String(const char* name, std::string S::*member) {
    return Add(
        name,
        [member](const Message& m, const FieldDescriptor* f, S* s) {
          s->*member = m.GetReflection()->GetString(m, f);
        },
        [member](const S& s, Message* m, const FieldDescriptor* f) {
          m->GetReflection()->SetString(m, f, s.*member);
        });
  }
  // A C++ enum whose values equal the proto enum's numbers.
  template <typename E>
  Binding& Enum(const char* name, E S::*member) {
    return Add(
        name,
        [member](const Message& m, const FieldDescriptor* f, S* s) {
          s->*member = static_cast<E>(m.GetReflection()->GetEnumValue(m, f));
        },
        [member](const S& s, Message* m, const FieldDescriptor* f) {
          m->GetReflection()->SetEnumValue(m, f, static_cast<int>(s.*member));
        });
  }
  // A repeated double: set when the message lists any.
  Binding& Doubles(const char* name, std::vector<double> S::*member) {
    fields_.push_back({name, true,
                       [member](const Message& m, const FieldDescriptor* f, S* s) {
                         const Reflection* r = m.GetReflection();
                         std::vector<double>& out = s->*member;
                         out.clear();
                         for (int i = 0; i < r->FieldSize(m, f); ++i)
                           out.push_back(r->GetRepeatedDouble(m, f, i));
                       },
                       [member](const S& s, Message* m, const FieldDescriptor* f) {
                         for (double v : s.*member) m->GetReflection()->AddDouble(m, f, v);
                       }});
    return *this;
  }
  template <typename Sub>
  Binding& Nested(const char* name, Sub S::*member, const Binding<Sub>& sub) {
    const Binding<Sub>* inner = &sub;
    return Add(
        name,
        [member, inner](const Message& m, const FieldDescriptor* f, S* s) {
          inner->Apply(m.GetReflection()->GetMessage(m, f), &(s->*member));
        },
        [member, inner](const S& s, Message* m, const FieldDescriptor* f) {
          inner->Fill(s.*member, m->GetReflection()->MutableMessage(m, f));
        });
  }

  void Apply(const Message& proto, S* out) const {
    const Descriptor* d = proto.GetDescriptor();
    const Reflection* r = proto.GetReflection();
    for (const Field& field : fields_) {
      const FieldDescriptor* f = d->FindFieldByName(field.name);
      SEEKMAP_CHECK(f != nullptr, "%s has no field %s", d->full_name().c_str(), field.name.c_str());
      const bool set = field.repeated ? r->FieldSize(proto, f) > 0 : r->HasField(proto, f);
      if (set) field.apply(proto, f, out);
    }
  }
  void Fill(const S& in, Message* proto) const {
    const Descriptor* d = proto->GetDescriptor();
    for (const Field& field : fields_) {
      const FieldDescriptor* f = d->FindFieldByName(field.name);
      SEEKMAP_CHECK(f != nullptr, "%s has no field %s", d->full_name().c_str(), field.name.c_str());
      field.fill(in, proto, f);
    }
  }
  // Fields of `d` without a binding, and bindings without a field.
  void Gaps(const Descriptor* d, std::vector<std::string>* out) const {
    std::set<std::string> bound;
    for (const Field& field : fields_) {
      bound.insert(field.name);
      if (d->FindFieldByName(field.name) == nullptr) {
        out->push_back(absl::StrCat(d->name(), ".", field.name, " (no such field)"));
      }
    }
    for (int i = 0; i < d->field_count(); ++i) {
      if (bound.count(d->field(i)->name()) == 0) {
        out->push_back(absl::StrCat(d->name(), ".", d->field(i)->name(), " (not bound)"));
      }
    }
  }

 private:
  struct Field {
    std::string name;
    bool repeated = false;
    ApplyFn apply;
    FillFn fill;
  };
  Binding& Add(const char* name, ApplyFn apply, FillFn fill) {
    fields_.push_back({name, false, std::move(apply), std::move(fill)});
    return *this;
  }
  std::vector<Field> fields_;
};

// --- the bindings, one per struct (built once, never destroyed) ---------

const Binding<slam::AdaptiveVoxelFilterOptions>& VoxelBinding() {
  using S = slam::AdaptiveVoxelFilterOptions;
  static const auto* b = &(*new Binding<S>())
                              .Double("max_length_m", &S::max_length_m)
                              .Int("min_num_points", &S::min_num_points)
                              .Double("max_range_m", &S::max_range_m);
  return *b;
}

const Binding<slam::RangeDataOptions>& RangeDataBinding() {
  using S = slam::RangeDataOptions;
  static const auto* b =
      &(*new Binding<S>())
           .Double("min_range_m", &S::min_range_m)
           .Double("max_range_m", &S::max_range_m)
           .Double("no_return_margin_m", &S::no_return_margin_m)
           .Double("missing_data_ray_length_m", &S::missing_data_ray_length_m)
           .Double("voxel_filter_size_m", &S::voxel_filter_size_m)
           .Nested("adaptive_voxel_filter", &S::adaptive_voxel_filter, VoxelBinding());
  return *b;
}

const Binding<slam::RangeDataInserterOptions>& InserterBinding() {
  using S = slam::RangeDataInserterOptions;
  static const auto* b = &(*new Binding<S>())
                              .Double("hit_probability", &S::hit_probability)
                              .Double("miss_probability", &S::miss_probability)
                              .Bool("insert_free_space", &S::insert_free_space)
                              .Double("free_space_margin_m", &S::free_space_margin_m);
  return *b;
}

const Binding<slam::SubmapOptions>& SubmapBinding() {
  using S = slam::SubmapOptions;
  static const auto* b = &(*new Binding<S>())
                              .Double("resolution_m", &S::resolution_m)
                              .Int("num_range_data", &S::num_range_data)
                              .Nested("inserter", &S::inserter, InserterBinding());
  return *b;
}

const Binding<slam::MotionFilterOptions>& MotionFilterBinding() {
  using S = slam::MotionFilterOptions;
  static const auto* b = &(*new Binding<S>())
                              .Double("max_time_s", &S::max_time_s)
                              .Double("max_distance_m", &S::max_distance_m)
                              .Double("max_angle_rad", &S::max_angle_rad);
  return *b;
}

const Binding<slam::RealTimeCorrelativeScanMatcherOptions>& RtcsmBinding() {
  using S = slam::RealTimeCorrelativeScanMatcherOptions;
  static const auto* b =
      &(*new Binding<S>())
           .Double("linear_search_window_m", &S::linear_search_window_m)
           .Double("angular_search_window_rad", &S::angular_search_window_rad)
           .Double("angular_search_step_rad", &S::angular_search_step_rad)
           .Double("max_range_for_angular_step_m", &S::max_range_for_angular_step_m)
           .Double("translation_delta_cost_weight", &S::translation_delta_cost_weight)
           .Double("rotation_delta_cost_weight", &S::rotation_delta_cost_weight);
  return *b;
}

const Binding<slam::ScanRefinerOptions>& RefinerBinding() {
  using S = slam::ScanRefinerOptions;
  static const auto* b = &(*new Binding<S>())
                              .Double("occupied_space_weight", &S::occupied_space_weight)
                              .Double("translation_weight", &S::translation_weight)
                              .Double("rotation_weight", &S::rotation_weight)
                              .Int("max_num_iterations", &S::max_num_iterations)
                              .Double("translation_tolerance_m", &S::translation_tolerance_m)
                              .Double("rotation_tolerance_rad", &S::rotation_tolerance_rad);
  return *b;
}

const Binding<slam::LocalSlamOptions>& LocalSlamBinding() {
  using S = slam::LocalSlamOptions;
  static const auto* b =
      &(*new Binding<S>())
           .Nested("range_data", &S::range_data, RangeDataBinding())
           .Bool("use_correlative_scan_matcher", &S::use_correlative_scan_matcher)
           .Nested("correlative_scan_matcher", &S::correlative_scan_matcher, RtcsmBinding())
           .Nested("scan_refiner", &S::scan_refiner, RefinerBinding())
           .Bool("regularize_towards_prediction", &S::regularize_towards_prediction)
           .Nested("motion_filter", &S::motion_filter, MotionFilterBinding())
           .Nested("submaps", &S::submaps, SubmapBinding());
  return *b;
}

const Binding<slam::FastCorrelativeScanMatcherOptions>& FcsmBinding() {
  using S = slam::FastCorrelativeScanMatcherOptions;
  static const auto* b =
      &(*new Binding<S>())
           .Int("branch_and_bound_depth", &S::branch_and_bound_depth)
           .Double("linear_search_window_m", &S::linear_search_window_m)
           .Double("angular_search_window_rad", &S::angular_search_window_rad)
           .Double("max_range_for_angular_step_m", &S::max_range_for_angular_step_m)
           .Double("min_score", &S::min_score);
  return *b;
}

const Binding<slam::LineExtractorOptions>& LineExtractorBinding() {
  using S = slam::LineExtractorOptions;
  static const auto* b = &(*new Binding<S>())
                              .Double("min_range_m", &S::min_range_m)
                              .Double("max_range_m", &S::max_range_m)
                              .Double("no_return_margin_m", &S::no_return_margin_m)
                              .Double("max_point_gap_m", &S::max_point_gap_m)
                              .Double("split_distance_m", &S::split_distance_m)
                              .Int("min_num_points", &S::min_num_points)
                              .Double("min_length_m", &S::min_length_m)
                              .Double("merge_angle_rad", &S::merge_angle_rad);
  return *b;
}

const Binding<pose_graph::PoseGraphOptimizerOptions>& OptimizerBinding() {
  using S = pose_graph::PoseGraphOptimizerOptions;
  static const auto* b = &(*new Binding<S>())
                              .Int("max_iterations", &S::max_iterations)
                              .Double("function_tolerance", &S::function_tolerance)
                              .Double("gradient_tolerance", &S::gradient_tolerance)
                              .Double("step_tolerance", &S::step_tolerance)
                              .Double("initial_lambda", &S::initial_lambda)
                              .Double("max_lambda", &S::max_lambda)
                              .Enum("linear_solver", &S::linear_solver);
  return *b;
}

const Binding<mapping::LoopClosureVerificationOptions>& VerificationBinding() {
  using S = mapping::LoopClosureVerificationOptions;
  static const auto* b = &(*new Binding<S>())
                              .Bool("enabled", &S::enabled)
                              .Double("drift_translation_base_m", &S::drift_translation_base_m)
                              .Double("drift_translation_per_m", &S::drift_translation_per_m)
                              .Double("drift_rotation_base_rad", &S::drift_rotation_base_rad)
                              .Double("drift_rotation_per_m_rad", &S::drift_rotation_per_m_rad)
                              .Double("gate_sigmas", &S::gate_sigmas)
                              .Double("immediate_translation_m", &S::immediate_translation_m)
                              .Double("immediate_rotation_rad", &S::immediate_rotation_rad)
                              .Int("corroboration_neighbours", &S::corroboration_neighbours)
                              .Int("neighbour_step_nodes", &S::neighbour_step_nodes)
                              .Int("min_agreeing_neighbours", &S::min_agreeing_neighbours)
                              .Double("agreement_translation_m", &S::agreement_translation_m)
                              .Double("agreement_rotation_rad", &S::agreement_rotation_rad)
                              .Double("max_residual_translation_m", &S::max_residual_translation_m)
                              .Double("max_residual_rotation_rad", &S::max_residual_rotation_rad);
  return *b;
}

const Binding<mapping::MapConsistencyOptions>& ConsistencyBinding() {
  using S = mapping::MapConsistencyOptions;
  static const auto* b = &(*new Binding<S>())
                              .Double("resolution_m", &S::resolution_m)
                              .Double("block_duration_s", &S::block_duration_s)
                              .Int("excluded_neighbour_blocks", &S::excluded_neighbour_blocks)
                              .Int("tolerance_cells", &S::tolerance_cells)
                              .Int("min_free_observations", &S::min_free_observations)
                              .Int("min_static_hits", &S::min_static_hits)
                              .Int("min_tested_per_block", &S::min_tested_per_block)
                              .Double("max_tiles", &S::max_tiles);
  return *b;
}

const Binding<mapping::MapBuilderOptions>& MappingBinding() {
  using S = mapping::MapBuilderOptions;
  static const auto* b =
      &(*new Binding<S>())
           .Nested("local", &S::local, LocalSlamBinding())
           .Int("optimize_every_n_nodes", &S::optimize_every_n_nodes)
           .Nested("loop_closure_matcher", &S::loop_closure_matcher, FcsmBinding())
           .Nested("loop_closure_voxel_filter", &S::loop_closure_voxel_filter, VoxelBinding())
           .Nested("loop_closure_refiner", &S::loop_closure_refiner, RefinerBinding())
           .Double("max_constraint_distance_m", &S::max_constraint_distance_m)
           .Double("sampling_ratio", &S::sampling_ratio)
           .Double("intra_submap_translation_weight", &S::intra_submap_translation_weight)
           .Double("intra_submap_rotation_weight", &S::intra_submap_rotation_weight)
           .Double("loop_closure_translation_weight", &S::loop_closure_translation_weight)
           .Double("loop_closure_rotation_weight", &S::loop_closure_rotation_weight)
           .Double("local_pose_translation_weight", &S::local_pose_translation_weight)
           .Double("local_pose_rotation_weight", &S::local_pose_rotation_weight)
           .Bool("loop_closure_information_from_hessian", &S::loop_closure_information_from_hessian)
           .Double("min_information_ratio", &S::min_information_ratio)
           .UInt64("max_matcher_cache_bytes", &S::max_matcher_cache_bytes)
           .Bool("extract_lines", &S::extract_lines)
           .Nested("line_extractor", &S::line_extractor, LineExtractorBinding())
           .Double("huber_scale", &S::huber_scale)
           .Nested("optimizer", &S::optimizer, OptimizerBinding())
           .Nested("verification", &S::verification, VerificationBinding())
           .Nested("consistency", &S::consistency, ConsistencyBinding());
  return *b;
}

const Binding<mapping::LocalizerOptions>& LocalizerBinding() {
  using S = mapping::LocalizerOptions;
  static const auto* b =
      &(*new Binding<S>())
           .Nested("range_data", &S::range_data, RangeDataBinding())
           .Double("resolution_m", &S::resolution_m)
           .Nested("inserter", &S::inserter, InserterBinding())
           .Nested("tracking_matcher", &S::tracking_matcher, RtcsmBinding())
           .Nested("refiner", &S::refiner, RefinerBinding())
           .Double("min_known_fraction", &S::min_known_fraction)
           .Double("min_tracking_score", &S::min_tracking_score)
           .Int("lost_after_bad_scans", &S::lost_after_bad_scans)
           .Nested("relocalization_matcher", &S::relocalization_matcher, FcsmBinding())
           .Nested("local_relocalization_matcher", &S::local_relocalization_matcher, FcsmBinding())
           .Int("local_searches_before_global", &S::local_searches_before_global)
           .Nested("relocalization_voxel_filter", &S::relocalization_voxel_filter, VoxelBinding())
           .Int("relocalize_every_n_scans", &S::relocalize_every_n_scans)
           .Int("confirm_after_good_scans", &S::confirm_after_good_scans)
           .Int("max_hypotheses", &S::max_hypotheses)
           .Double("hypothesis_separation_m", &S::hypothesis_separation_m)
           .Double("hypothesis_separation_rad", &S::hypothesis_separation_rad)
           .Double("search_score_margin", &S::search_score_margin)
           .Int("drop_after_bad_scans", &S::drop_after_bad_scans)
           .Double("drop_score_margin", &S::drop_score_margin)
           .Double("score_smoothing", &S::score_smoothing)
           .Double("merge_distance_m", &S::merge_distance_m)
           .Double("merge_angle_rad", &S::merge_angle_rad)
           .Double("lost_radius_m", &S::lost_radius_m)
           .Double("lost_radius_per_m", &S::lost_radius_per_m)
           .Int("open_map_after_far_searches", &S::open_map_after_far_searches);
  return *b;
}

const Binding<navgraph::DoorDetectorOptions>& DoorBinding() {
  using S = navgraph::DoorDetectorOptions;
  static const auto* b = &(*new Binding<S>())
                              .Double("min_door_width_m", &S::min_door_width_m)
                              .Double("max_door_width_m", &S::max_door_width_m)
                              .Double("jamb_window_m", &S::jamb_window_m)
                              .Double("max_passage_length_m", &S::max_passage_length_m)
                              .Double("min_crossing_m", &S::min_crossing_m)
                              .Double("min_step_m", &S::min_step_m);
  return *b;
}

const Binding<navgraph::NavGraphOptions>& NavGraphBinding() {
  using S = navgraph::NavGraphOptions;
  static const auto* b = &(*new Binding<S>())
                              .Double("node_spacing_m", &S::node_spacing_m)
                              .Double("min_node_spacing_m", &S::min_node_spacing_m)
                              .Double("door_region_radius_m", &S::door_region_radius_m)
                              .Double("door_merge_distance_m", &S::door_merge_distance_m)
                              .Double("door_crossing_extension_m", &S::door_crossing_extension_m)
                              .Double("visibility_tolerance_m", &S::visibility_tolerance_m)
                              .Double("switch_hysteresis_m", &S::switch_hysteresis_m)
                              .Bool("detect_doors", &S::detect_doors)
                              .Bool("opening_check", &S::opening_check)
                              .Double("opening_memory_m", &S::opening_memory_m)
                              .Nested("door", &S::door, DoorBinding());
  return *b;
}

const Binding<vision::KMeansOptions>& KMeansBinding() {
  using S = vision::KMeansOptions;
  static const auto* b = &(*new Binding<S>())
                              .Int("num_clusters", &S::num_clusters)
                              .Double("alpha", &S::alpha)
                              .Int("max_iterations", &S::max_iterations)
                              .UInt64("seed", &S::seed);
  return *b;
}

const Binding<vision::RfchOptions>& RfchBinding() {
  using S = vision::RfchOptions;
  static const auto* b = &(*new Binding<S>())
                              .Nested("kmeans", &S::kmeans, KMeansBinding())
                              .Int("d_max_px", &S::d_max_px)
                              .Bool("black_background", &S::black_background)
                              .Double("threshold_fraction", &S::threshold_fraction);
  return *b;
}

const Binding<vision::DetectorOptions>& RfchDetectorBinding() {
  using S = vision::DetectorOptions;
  static const auto* b = &(*new Binding<S>())
                              .Int("window_px", &S::window_px)
                              .Int("window_height_px", &S::window_height_px)
                              .Int("step_px", &S::step_px)
                              .Enum("similarity", &S::similarity)
                              .Double("window_object_fraction", &S::window_object_fraction)
                              .Bool("window_object_shape", &S::window_object_shape)
                              .Enum("scene_ratio", &S::scene_ratio);
  return *b;
}

const Binding<vision::TeachingOptions>& TeachingBinding() {
  using S = vision::TeachingOptions;
  static const auto* b = &(*new Binding<S>())
                              .Bool("compensate_brightness", &S::compensate_brightness)
                              .Int("min_threshold", &S::min_threshold)
                              .Int("max_threshold", &S::max_threshold)
                              .Double("discarded_pixel_penalty", &S::discarded_pixel_penalty)
                              .Int("erode_kernel_px", &S::erode_kernel_px)
                              .Bool("grow", &S::grow)
                              .Double("noise_floor_mads", &S::noise_floor_mads)
                              .Int("min_grow_threshold", &S::min_grow_threshold)
                              .Int("close_kernel_px", &S::close_kernel_px)
                              .Bool("fill_holes", &S::fill_holes)
                              .Double("min_component_fraction", &S::min_component_fraction)
                              .Int("min_mask_pixels", &S::min_mask_pixels)
                              .Double("min_mask_fraction", &S::min_mask_fraction)
                              .Double("max_mask_fraction", &S::max_mask_fraction)
                              .Int("min_image_side_px", &S::min_image_side_px)
                              .Int("max_image_side_px", &S::max_image_side_px);
  return *b;
}

const Binding<vision::SiftVerifierOptions>& SiftBinding() {
  using S = vision::SiftVerifierOptions;
  static const auto* b = &(*new Binding<S>())
                              .Double("ratio", &S::ratio)
                              .Double("min_match_fraction", &S::min_match_fraction)
                              .Int("min_matches", &S::min_matches)
                              .Double("geometric_tolerance", &S::geometric_tolerance);
  return *b;
}

const Binding<vision::ShapeRerankOptions>& RerankBinding() {
  using S = vision::ShapeRerankOptions;
  static const auto* b =
      &(*new Binding<S>()).Double("weight", &S::weight).Int("candidates", &S::candidates);
  return *b;
}

const Binding<runtime::ObjectPipelineOptions>& DetectorBinding() {
  using S = runtime::ObjectPipelineOptions;
  static const auto* b = &(*new Binding<S>())
                              .Int("detection_width_px", &S::detection_width_px)
                              .String("descriptors", &S::descriptors)
                              .Nested("rfch", &S::rfch, RfchBinding())
                              .Nested("detector", &S::detector, RfchDetectorBinding())
                              .Doubles("train_scales", &S::train_scales)
                              .Nested("teaching", &S::teaching, TeachingBinding())
                              .Nested("sift", &S::sift, SiftBinding())
                              .Bool("shape_rerank", &S::shape_rerank)
                              .Nested("rerank", &S::rerank, RerankBinding())
                              .Int("thumbnail_px", &S::thumbnail_px)
                              .Int("detect_threads", &S::detect_threads);
  return *b;
}

// The struct's IsValid as a status.
template <typename S>
absl::Status Valid(const S& options) {
  std::string error;
  if (options.IsValid(&error)) return absl::OkStatus();
  return absl::InvalidArgumentError(error);
}

template <typename S, typename P>
P Filled(const Binding<S>& binding, const S& options) {
  P proto;
  binding.Fill(options, &proto);
  return proto;
}

}  // namespace

absl::StatusOr<mapping::MapBuilderOptions> ToMapBuilderOptions(const v1::MappingOptions& proto) {
  mapping::MapBuilderOptions options;
  MappingBinding().Apply(proto, &options);
  if (absl::Status s = Valid(options); !s.ok()) return s;
  return options;
}

absl::StatusOr<mapping::LocalizerOptions> ToLocalizerOptions(
    const v1::LocalizerOptions& proto, const mapping::MapBuilderOptions& mapping) {
  mapping::LocalizerOptions options = mapping::LocalizerOptions::FromMapping(mapping);
  LocalizerBinding().Apply(proto, &options);
  if (absl::Status s = Valid(options); !s.ok()) return s;
  return options;
}

const Binding<navigation::PlannerOptions>& PlannerBinding() {
  using S = navigation::PlannerOptions;
  static const auto* b = &(*new Binding<S>())
                              .Int("entry_candidates", &S::entry_candidates)
                              .Bool("shortcut", &S::shortcut);
  return *b;
}

const Binding<navigation::FollowerOptions>& FollowerBinding() {
  using S = navigation::FollowerOptions;
  static const auto* b = &(*new Binding<S>())
                              .Double("max_speed_mps", &S::max_speed_mps)
                              .Double("max_angular_speed_radps", &S::max_angular_speed_radps)
                              .Double("waypoint_tolerance_m", &S::waypoint_tolerance_m)
                              .Double("goal_tolerance_m", &S::goal_tolerance_m)
                              .Double("goal_heading_tolerance_rad", &S::goal_heading_tolerance_rad)
                              .Double("turn_in_place_rad", &S::turn_in_place_rad)
                              .Double("heading_gain", &S::heading_gain)
                              .Double("robot_radius_m", &S::robot_radius_m)
                              .Double("side_margin_m", &S::side_margin_m)
                              .Double("stop_distance_m", &S::stop_distance_m)
                              .Double("slow_distance_m", &S::slow_distance_m);
  return *b;
}

const Binding<runtime::NavigatorOptions>& NavigatorBinding() {
  using S = runtime::NavigatorOptions;
  static const auto* b = &(*new Binding<S>())
                              .Nested("planner", &S::planner, PlannerBinding())
                              .Nested("follower", &S::follower, FollowerBinding())
                              .Double("clearance_margin_m", &S::clearance_margin_m)
                              .Millis("blocked_timeout_ms", &S::blocked_timeout)
                              .Millis("stall_timeout_ms", &S::stall_timeout);
  return *b;
}

const Binding<search::ScheduleOptions>& ScheduleBinding() {
  using S = search::ScheduleOptions;
  static const auto* b = &(*new Binding<S>())
                              .Int("headings", &S::headings)
                              .Int("pans", &S::pans)
                              .Double("pan_span_rad", &S::pan_span_rad)
                              .Double("tilt_rad", &S::tilt_rad);
  return *b;
}

const Binding<runtime::CandidateCheckOptions>& CandidateCheckBinding() {
  using S = runtime::CandidateCheckOptions;
  static const auto* b = &(*new Binding<S>())
                              .Doubles("scales", &S::scales)
                              .Double("shape_weight", &S::shape_weight)
                              .Double("score", &S::score)
                              .Double("sift_score", &S::sift_score);
  return *b;
}

const Binding<runtime::SearchTaskOptions>& SearchBinding() {
  using S = runtime::SearchTaskOptions;
  static const auto* b = &(*new Binding<S>())
                              .Nested("schedule", &S::schedule, ScheduleBinding())
                              .Double("detection_zoom", &S::detection_zoom)
                              .Int("candidates_per_object", &S::candidates_per_object)
                              .Double("verify_range_per_zoom_m", &S::verify_range_per_zoom_m)
                              .Double("verify_default_zoom", &S::verify_default_zoom)
                              .Double("settle_s", &S::settle_s)
                              .Double("bearing_sigma_rad", &S::bearing_sigma_rad)
                              .Double("range_sigma_m", &S::range_sigma_m)
                              .Millis("step_timeout_ms", &S::step_timeout)
                              .Nested("check", &S::check, CandidateCheckBinding())
                              .Double("second_look_m", &S::second_look_m);
  return *b;
}

absl::StatusOr<runtime::NavigatorOptions> ToNavigatorOptions(const v1::NavigatorOptions& proto) {
  runtime::NavigatorOptions options;
  NavigatorBinding().Apply(proto, &options);
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  return options;
}

absl::StatusOr<runtime::SearchTaskOptions> ToSearchTaskOptions(
    const v1::SearchOptions& proto, const runtime::ObjectPipelineOptions& pipeline) {
  runtime::SearchTaskOptions options;
  SearchBinding().Apply(proto, &options);
  options.pipeline = pipeline;
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  return options;
}

absl::StatusOr<navgraph::NavGraphOptions> ToNavGraphOptions(const v1::NavGraphOptions& proto) {
  navgraph::NavGraphOptions options;
  NavGraphBinding().Apply(proto, &options);
  if (absl::Status s = options.Validate(); !s.ok()) {
    // Its messages read "navgraph.<field>: ...": the path inside the block.
    std::string message(s.message());
    if (message.rfind("navgraph.", 0) == 0) message = message.substr(9);
    return absl::InvalidArgumentError(message);
  }
  return options;
}

absl::StatusOr<runtime::ObjectPipelineOptions> ToObjectPipelineOptions(
    const v1::DetectorOptions& proto) {
  runtime::ObjectPipelineOptions options;
  DetectorBinding().Apply(proto, &options);
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  return options;
}

v1::MappingOptions ToProto(const mapping::MapBuilderOptions& options) {
  return Filled<mapping::MapBuilderOptions, v1::MappingOptions>(MappingBinding(), options);
}
v1::LocalizerOptions ToProto(const mapping::LocalizerOptions& options) {
  return Filled<mapping::LocalizerOptions, v1::LocalizerOptions>(LocalizerBinding(), options);
}
v1::NavGraphOptions ToProto(const navgraph::NavGraphOptions& options) {
  return Filled<navgraph::NavGraphOptions, v1::NavGraphOptions>(NavGraphBinding(), options);
}
v1::NavigatorOptions ToProto(const runtime::NavigatorOptions& options) {
  return Filled<runtime::NavigatorOptions, v1::NavigatorOptions>(NavigatorBinding(), options);
}
v1::SearchOptions ToProto(const runtime::SearchTaskOptions& options) {
  return Filled<runtime::SearchTaskOptions, v1::SearchOptions>(SearchBinding(), options);
}
v1::DetectorOptions ToProto(const runtime::ObjectPipelineOptions& options) {
  return Filled<runtime::ObjectPipelineOptions, v1::DetectorOptions>(DetectorBinding(), options);
}

std::vector<std::string> UnboundOptionFields() {
  std::vector<std::string> gaps;
  VoxelBinding().Gaps(v1::AdaptiveVoxelFilterOptions::descriptor(), &gaps);
  RangeDataBinding().Gaps(v1::RangeDataOptions::descriptor(), &gaps);
  InserterBinding().Gaps(v1::RangeDataInserterOptions::descriptor(), &gaps);
  SubmapBinding().Gaps(v1::SubmapOptions::descriptor(), &gaps);
  MotionFilterBinding().Gaps(v1::MotionFilterOptions::descriptor(), &gaps);
  RtcsmBinding().Gaps(v1::RealTimeCorrelativeScanMatcherOptions::descriptor(), &gaps);
  RefinerBinding().Gaps(v1::ScanRefinerOptions::descriptor(), &gaps);
  LocalSlamBinding().Gaps(v1::LocalSlamOptions::descriptor(), &gaps);
  FcsmBinding().Gaps(v1::FastCorrelativeScanMatcherOptions::descriptor(), &gaps);
  LineExtractorBinding().Gaps(v1::LineExtractorOptions::descriptor(), &gaps);
  OptimizerBinding().Gaps(v1::PoseGraphOptimizerOptions::descriptor(), &gaps);
  MappingBinding().Gaps(v1::MappingOptions::descriptor(), &gaps);
  LocalizerBinding().Gaps(v1::LocalizerOptions::descriptor(), &gaps);
  DoorBinding().Gaps(v1::DoorDetectorOptions::descriptor(), &gaps);
  NavGraphBinding().Gaps(v1::NavGraphOptions::descriptor(), &gaps);
  KMeansBinding().Gaps(v1::KMeansOptions::descriptor(), &gaps);
  RfchBinding().Gaps(v1::RfchOptions::descriptor(), &gaps);
  RfchDetectorBinding().Gaps(v1::RfchDetectorOptions::descriptor(), &gaps);
  TeachingBinding().Gaps(v1::TeachingOptions::descriptor(), &gaps);
  SiftBinding().Gaps(v1::SiftVerifierOptions::descriptor(), &gaps);
  RerankBinding().Gaps(v1::ShapeRerankOptions::descriptor(), &gaps);
  DetectorBinding().Gaps(v1::DetectorOptions::descriptor(), &gaps);
  PlannerBinding().Gaps(v1::PlannerOptions::descriptor(), &gaps);
  FollowerBinding().Gaps(v1::FollowerOptions::descriptor(), &gaps);
  NavigatorBinding().Gaps(v1::NavigatorOptions::descriptor(), &gaps);
  ScheduleBinding().Gaps(v1::SearchScheduleOptions::descriptor(), &gaps);
  SearchBinding().Gaps(v1::SearchOptions::descriptor(), &gaps);
  return gaps;
}

}  // namespace seekmap::convert
