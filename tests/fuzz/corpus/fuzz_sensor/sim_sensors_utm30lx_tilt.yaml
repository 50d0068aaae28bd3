# Hokuyo UTM-30LX (pulsed 905 nm time-of-flight line scanner) on a tilting unit that nods it about
# its horizontal axis: one organized row per scan line. Datasheet numbers are from Hokuyo's UTM-30LX
# specification (as quoted in issue 5); "assumed" numbers are not published and are chosen to be
# plausible; "chosen" numbers are settings of the simulation, not of the device.
name: utm30lx_tilt
kind: scanning_laser
summary: Hokuyo UTM-30LX on a tilt unit, 270 deg x 1081 beams, tilt -30..30 deg, 0.1-30 m, veiling points
line_fov_deg: 270                # datasheet: scan angle 270 deg
line_step_deg: 0.25              # datasheet: angular resolution 0.25 deg (1081 steps)
sweep_axis: tilt                 # a nodding (tilt) unit, lines horizontal
sweep_min_deg: -30               # assumed: tilt sweep -30..+30 deg (typical nodding units sweep +-30..45 deg)
sweep_max_deg: 30
sweep_step_deg: 0.25             # assumed: one line per 0.25 deg of tilt, square sampling with the line step
optical_offset_x_m: 0            # assumed: optical centre on the unit's vertical mid-plane
optical_offset_y_m: -0.02        # assumed: optical centre 2 cm above the tilt axis (y is down)
optical_offset_z_m: 0            # assumed: optical centre over the tilt axis, not in front of it
min_range_m: 0.1                 # datasheet: detection range 0.1-30 m
max_range_m: 30
sigma_m: 0.01                    # datasheet: repeatability sigma < 10 mm (0.1-10 m); taken at the bound
bias_reference_reflectivity: 0.6 # chosen: the scene's default material reads without reflectivity bias
bias_reflectivity_m: 0.02        # assumed: darker reads longer, +10 mm at reflectivity 0.1 (weaker echo, later threshold crossing)
bias_incidence_m: 0.02           # assumed: +10 mm at 60 deg incidence (weaker, broadened echo)
bias_max_m: 0.03                 # datasheet: accuracy +-30 mm (0.1-10 m); the bias stays inside it
beam_divergence_mrad: 4.4        # assumed: 0.25 deg, one angular step, so the spots tile the line without gaps
beam_exit_diameter_m: 0.004      # assumed: beam diameter at the window
footprint_rays: 8                # chosen: sub-rays per spot, enough for a blend that varies smoothly across an edge
veiling_points: true             # a spot split by a jump edge returns a point between the surfaces
edge_filter: false               # the UTM-30LX reports its echoes unfiltered
edge_filter_jump_m: 0.05         # assumed: used only with edge_filter on (5 sigma)
