# MESA Imaging SwissRanger SR4000 (standard field of view, 30 MHz modulation), a continuous-wave
# time-of-flight camera. Sources: the MESA SR4000 data sheet and user manual, with figures as they
# are quoted there and in the papers that characterise the camera (e.g. Chiabrando et al., "Sensors
# for 3D imaging: metric evaluation and calibration of a CCD/CMOS time-of-flight camera", Sensors 9,
# 2009); the documents were not at hand to re-check. The noise law is Lange & Seitz, "Solid-state
# time-of-flight range camera", IEEE J. Quantum Electronics 37(3), 2001. "assumed" marks numbers
# that no source gives.
name: sr4000
kind: time_of_flight
summary: SwissRanger SR4000 ToF, 176x144, 43.6x34.6 deg, 5 m unambiguous, mixed pixels, phase wrap
width: 176                     # pixel array 176 (h) x 144 (v) (data sheet)
height: 144
fx: 220.0157                   # from the 43.6 deg horizontal field of view: 88 / tan(21.8 deg)
fy: 231.1654                   # from the 34.6 deg vertical field of view: 72 / tan(17.3 deg)
cx: 87.5                       # principal point at the image centre (assumed)
cy: 71.5
min_range_m: 0.1               # near end of the operating range quoted for the SR4000 (nearer, the
                               # pixels saturate; not re-checked); the calibrated range, where the
                               # accuracy figures hold, is 0.8-5.0 m (data sheet)
modulation_frequency_hz: 30e6  # 30 MHz default (29/30/31 MHz selectable; data sheet):
                               # c / (2 f) = 4.9965 m, the data sheet's 5 m non-ambiguity range
min_amplitude: 0.02            # assumed: returns below 2% of the reference amplitude (sigma > 7x the
                               # reference) are dropped, as the driver's amplitude threshold does; a
                               # 99% wall on axis stays above it out to 14 m (and wraps)
reference_sigma_m: 0.004       # repeatability (1 sigma) 4 mm typ. (data sheet: centre of the image,
reference_range_m: 2.0         #   target at 2 m, 99% reflectivity)
reference_reflectivity: 0.99
background_ratio: 0.0          # assumed: indoors the camera's own light dominates the offset, so
                               # sigma ~ 1 / sqrt(amplitude) (Lange & Seitz 2001, shot-noise limit)
illumination_falloff_exponent: 4  # assumed: cos^4 natural vignetting off the optical axis (the
                                  # LED array's beam profile is not published)
wiggle_amplitude_m: 0.01       # absolute accuracy +-10 mm typ. (data sheet: calibrated range, 99%
                               # target), modelled as the range-periodic "wiggling" error
wiggle_cycles: 4               # 4 periods per unambiguous range (1.25 m): odd harmonics of the
                               # modulation aliased by the 4-tap phase sampling (Lange 2000, PhD
                               # thesis, Siegen; measured on ToF cameras by Lindner & Kolb 2006)
wiggle_phase_deg: 0            # assumed (differs from camera to camera)
sub_rays_per_axis: 3           # assumed: 3 x 3 jittered sub-rays sample each pixel's footprint
