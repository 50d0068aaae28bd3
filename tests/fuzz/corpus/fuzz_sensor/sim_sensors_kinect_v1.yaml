# Microsoft Kinect v1 (PrimeSense structured light), as its depth stream reaches a user through the
# OpenNI driver. Every number's source is beside it; "fitted" numbers were tuned so that simulated scans
# reproduce the statistics of the real Kinect v1 scans in ../shared/data/real/mosd-learn/ (issue 5; the
# test sim_KinectVsReal checks them).
name: kinect_v1
kind: structured_light
summary: Kinect v1 structured light, 640x480, 0.5-4 m, projector shadows, 1/8 px disparity
width: 640                       # depth image of the OpenNI driver (VGA)
height: 480
fx: 580                          # IR camera focal length ~580 px (Smisek et al. 2011; Khoshelham & Elberink 2012)
fy: 580
cx: 319.5                        # principal point at the image centre (calibrations differ by a few px)
cy: 239.5
min_depth_m: 0.5                 # operating range 0.5-4 m (Khoshelham & Elberink 2012; OpenNI default)
max_depth_m: 4.0
baseline_m: 0.075                # projector-camera baseline 7.5 cm (Khoshelham & Elberink 2012)
projector_shadows: true          # points the projector does not light return nothing
disparity_step_px: 0.125         # disparity measured to 1/8 px (Konolige & Mihelich 2010; Khoshelham & Elberink 2012)
depth_rounding_m: 0.001          # the driver reports depth in whole millimetres
axial_a_m: 0.0012                # Nguyen, Izadi & Lovell 2012, eq. (4): sigma_z = 0.0012 + b (z - 0.4)^2
axial_b_per_m: 0.0023            # fitted to the real scans; Nguyen et al. give 0.0019, which makes sigma 11% low at 1.2-1.5 m
axial_z0_m: 0.4
axial_angle_m: 0.0001            # Nguyen et al. 2012, eq. (4): + 0.0001 / sqrt(z) theta^2 / (pi/2 - theta)^2
lateral_a_px: 0.8                # Nguyen et al. 2012, eq. (3): sigma_L = 0.8 + 0.035 theta / (pi/2 - theta) px
lateral_b_px: 0.035
max_noise_incidence_deg: 75      # Nguyen et al. fit their angle terms for theta up to ~70-80 deg
matching_window_px: 15           # fitted: real residual correlation 0.83 / 0.60 / 0.39 at 1 / 4 / 8 px (sim 0.80 / 0.63 / 0.41)
correlated_fraction: 0.95        # fitted: as above (the rest of the disparity noise is white)
grazing_dropout_start_deg: 70    # returns thin out at grazing incidence (Nguyen et al. 2012, fig. 5: no data past ~80 deg)
grazing_dropout_end_deg: 85
dark_reflectivity: 0.1           # dark (IR-absorbing) surfaces return no pattern (Khoshelham & Elberink 2012)
specular_dropout: 0.8            # specular surfaces reflect the pattern away (Khoshelham & Elberink 2012)
artifact_density: 0              # no reflectance-artifact patches
