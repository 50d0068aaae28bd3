# The structured-lighting range scanner of the supervised-modeling paper
# (../shared/papers/supervised-world-modeling-with-primitives.md, section 1): "very noisy", additive
# noise, "non-uniformly sampled, meaning the distance between two neighboring points on the x-sampling
# axis can be much larger than the distance between two neighboring points on the y-sampling axis", and
# "a high concentration of reflectance points (artifacts of the structured lighting system)" that
# "cause large variations in surface normal and curvature values for all points surrounding" them.
# The paper gives no numbers; those below are assumed to reproduce its description and say so.
name: sandia_sl
kind: structured_light
summary: Sandia structured-light scanner, 4:1 column:row spacing, additive noise, reflectance artifacts
width: 200                       # assumed: 200 stripe positions across ...
height: 500                      # ... and 500 samples along each stripe
fx: 175                          # assumed: columns 4x as far apart as rows (fy / fx = 4), 60 x 39 deg field
fy: 700
cx: 99.5
cy: 249.5
min_depth_m: 0.5                 # assumed: a room-sized industrial cell
max_depth_m: 8.0
baseline_m: 0.3                  # assumed projector-camera triangulation baseline
projector_shadows: true          # structured lighting: no return where the projector is blocked
disparity_step_px: 0             # stripe positions are measured continuously (no sub-pixel disparity steps)
depth_rounding_m: 0
axial_a_m: 0.004                 # assumed additive noise, 4 mm at every range ("very noisy")
axial_b_per_m: 0
axial_z0_m: 0
axial_angle_m: 0
lateral_a_px: 0                  # no lateral noise model
lateral_b_px: 0
max_noise_incidence_deg: 75
matching_window_px: 1            # the additive noise is white
correlated_fraction: 0
grazing_dropout_start_deg: 80    # assumed
grazing_dropout_end_deg: 88
dark_reflectivity: 0.05          # assumed: only very dark surfaces lose the stripe
specular_dropout: 0              # specular surfaces do not drop out here: they give the artifacts below
artifact_density: 0.004          # assumed: reflectance-artifact patch centres per pixel on a fully specular surface
artifact_patch_px: 1             # 3 x 3 pixel patches
artifact_sigma_m: 0.03           # assumed: spurious returns scattered +-3 cm along the ray
