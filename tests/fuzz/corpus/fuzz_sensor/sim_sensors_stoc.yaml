# Videre Design STOC (stereo on a chip, STOC-9cm): two 640x480 global-shutter CMOS imagers 9 cm
# apart with SRI's Small Vision System (SVS) area-correlation stereo on the device, as its point
# cloud reaches a user (the left camera is the reference). Sources: "STOC User's Manual" 1.2 (Videre
# Design 2006, "STOC manual"), "Small Vision System User Manual" (SRI/Videre, "SVS manual"), the
# MT9V022 datasheet (Aptina). "assumed" marks numbers the STOC does not fix (lens, horopter offset)
# or that no source gives.
name: stoc
kind: stereo
summary: Videre STOC passive stereo, 640x480, 9 cm, 1/16 px disparity, holes on textureless surfaces and in occlusions
width: 640                       # 640x480 (VGA) imagers (STOC manual, sections 1 and 3.1)
height: 480
fx: 1000                         # assumed 6.0 mm lens (the STOC takes miniature M12 lenses, wide-angle to telephoto, STOC manual
fy: 1000                         #   sections 1 and 3) on the MT9V022's 6.0 um pixels (datasheet): 6.0 / 0.006 = 1000 px, FOV 35.5 x 27.0 deg
cx: 319.5                        # assumed: principal point at the image centre (rectified images)
cy: 239.5
min_depth_m: 0.804               # the horopter: SVS searches 64 disparities (STOC manual, section 3.3) from an X offset of 48 px
max_depth_m: 1.875               #   (assumed, set for tabletop work at about 1 m; SVS manual, section 2.4.5): z = f b / d, d in [48, 112] px
baseline_m: 0.09                 # imagers a fixed 9 cm apart (STOC manual, section 3)
disparity_sigma_px: 0.15         # issue 5's default; the shared real stereo scan (../shared/data/real/table_scene_mug_stereo_textured.pcd:
                                 #   640x480, its 1/z steps give 1/16 px at f b = 87 px m, i.e. 9 cm at its fitted f = 964 px; a textured
                                 #   projector on; not known to be a STOC) shows 0.12-0.14 px on its table at 0.9-1.0 m
disparity_step_px: 0.0625        # matches interpolated to 1/16 px (STOC manual, section 3.3; SVS manual, section 2.4.4); the first
                                 #   STOC firmware sent only the top 8 of the 10 bits over IEEE 1394 (1/4 px): set 0.25 for that
correlation_window_px: 9         # SVS manual, section 2.4.7: "typical sizes for the window are 9x9 or 11x11"
fattening_threshold_px: 1.0      # assumed: a disparity jump of more than 1 px inside the window is a depth edge
correlated_fraction: 0.97        # fitted: the real stereo scan above has residual correlations 0.91 / 0.86 / 0.74 at 1 / 2 / 4 columns
noise_window_px: 17              #   (0.8-1.0 m, after a quadratic fit); noise shared over 17 px gives 0.97 (1 - L/17): 0.91 / 0.86 / 0.74
left_right_check: true           # SVS's left/right check (svsSP.lr, SVS manual, section 5.1), on in the STOC's filters (section 3.3)
dark_reflectivity: 0.05          # assumed: very dark surfaces give too little image texture for the confidence (texture) filter
