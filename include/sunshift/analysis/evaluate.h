// Scoring the analysis against ground truth: sky IoU, horizon roll and mid-height errors,
// cloud accuracy, per image and over a set (`sunshift evaluate`). A ground-truth folder holds
//   images/NAME.(jpg|png)        the photos
//   masks_sky/NAME.png           optional: 255 = sky, 0 = ground (read as grey, > 127 is sky)
//   masks_cloud/NAME.png         optional: 255 = cloud, 0 = clear sky (> 127 is cloud), scored
//                                over the ground truth's sky (all pixels without a sky mask)
//   label.csv                    optional: filename, slope, offset (horizon y = slope x +
//                                offset x height, pixels, origin top left, y down); further
//                                columns are ignored
// as the shared horizon_uav_dev set does; what a folder lacks is not scored.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <sunshift/analysis/scene.h>
#include <sunshift/core/image.h>

namespace sunshift::analysis {

/// Intersection over union of two binary masks (a pixel is in where its value > 0.5), same
/// size. Both empty (no pixel in either): 1.
double mask_iou(const ImageF& a, const ImageF& b);

/// Fraction of the pixels where `a` and `b` agree (> 0.5 both or neither), counting only
/// where `within` > 0.5 (every pixel when `within` is empty). No pixel counted: 1.
double mask_agreement(const ImageF& a, const ImageF& b, const ImageF& within = {});

/// The pixels a three-level truth mask scores: 1 where `truth` is at most 0.25 or at least
/// 0.75 (0 or 1 after thresholding at 0.5) and `within` > 0.5 (or `within` is empty), 0
/// where it is mid-grey (an annotator's "unscored": thin or ambiguous cloud, an object in the
/// sky, the ground of a landscape) or outside `within`.
ImageF scored_pixels(const ImageF& truth, const ImageF& within = {});

/// A straight horizon: y = slope x + intercept (pixels, y down).
struct Line {
    double slope = 0.0, intercept_px = 0.0;
    double roll_deg() const;                 ///< atan(slope): positive descends to the right
    double y_at(double x) const { return slope * x + intercept_px; }
};

/// The scene's horizon as a Line (through its crossings of x = 0 and x = width).
Line horizon_line(const Scene& scene);

/// Errors of an estimated horizon against the true one on a width x height image: the
/// difference of their roll angles (degrees, in [0, 90]) and of their heights at the centre
/// column as a fraction of the height, unsigned and signed (positive: the estimate lies below
/// the truth, i.e. too little sky; a set's mean shows a bias the unsigned errors hide).
struct HorizonError {
    double roll_deg = 0.0;
    double mid_height = 0.0;
    double mid_height_signed = 0.0;
};
HorizonError horizon_error(const Line& estimate, const Line& truth, int width, int height);

/// One image's scores (a missing truth leaves its score empty).
struct ImageScore {
    std::string name;
    std::optional<double> sky_iou;
    std::optional<HorizonError> horizon;
    std::optional<double> cloud_accuracy;
    bool sky_only_split = false;  ///< the truth is all sky but the analysis found ground
    double analysis_ms = 0.0;
};

/// Summary of one score over a set: count, mean, median, 90th percentile, min and max.
struct Summary {
    int n = 0;
    double mean = 0, median = 0, p90 = 0, min = 0, max = 0;
};
Summary summarise(std::vector<double> values);

}  // namespace sunshift::analysis
