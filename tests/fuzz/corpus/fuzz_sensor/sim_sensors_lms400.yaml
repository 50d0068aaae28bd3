# SICK LMS400 (visible red laser, high-precision short-range line scanner) on a pan/tilt unit, here
# panning a vertical scan line across the scene: one organized row per scan line (the cloud is the
# transpose of an image). Datasheet numbers are from SICK's LMS400 specification (as quoted in issue
# 5); "assumed" numbers are not published and are chosen to be plausible; "chosen" numbers are
# settings of the simulation or of the device's configurable ranges.
name: lms400
kind: scanning_laser
summary: SICK LMS400 on a pan unit, 70 deg at 0.2 deg, pan -40..40 deg, 0.7-3 m, sigma 3 mm, edge filter on
line_fov_deg: 70                 # datasheet: scanning angle 70 deg
line_step_deg: 0.2               # chosen within the datasheet's 0.1-1 deg angular resolution (351 beams)
sweep_axis: pan                  # the line is vertical; the unit pans it about its vertical axis
sweep_min_deg: -40               # assumed: pan sweep -40..+40 deg
sweep_max_deg: 40
sweep_step_deg: 0.2              # assumed: one line per 0.2 deg of pan, square sampling with the line step
optical_offset_x_m: 0            # assumed: optical centre on the pan axis sideways
optical_offset_y_m: 0            # assumed: at the height of the unit's origin
optical_offset_z_m: 0.03         # assumed: optical centre 3 cm in front of the pan axis
min_range_m: 0.7                 # datasheet: operating range 0.7-3.0 m
max_range_m: 3.0
sigma_m: 0.003                   # datasheet: statistical error 3 mm (1 sigma)
bias_reference_reflectivity: 0.6 # chosen: the scene's default material reads without reflectivity bias
bias_reflectivity_m: 0.005       # assumed: +2.5 mm at reflectivity 0.1 (weaker echo)
bias_incidence_m: 0.004          # assumed: +2 mm at 60 deg incidence
bias_max_m: 0.004                # datasheet: systematic error +-4 mm; the bias stays inside it
beam_divergence_mrad: 1.7        # assumed: about 0.1 deg, the finest angular step
beam_exit_diameter_m: 0.002      # assumed: beam diameter at the window
footprint_rays: 8                # chosen: sub-rays per spot
veiling_points: true             # without the filter a split spot returns a point between the surfaces
edge_filter: true                # issue 5 / SICK: the LMS400's edge filter is on (it rejects distorted echoes)
edge_filter_jump_m: 0.02         # assumed: a range gap above ~7 sigma inside one spot is a split echo
