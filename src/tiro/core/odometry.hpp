// tiro::Odometry: the paper's tilt-aware radar-inertial odometry behind one entry point.
// Feed IMU samples (up to at least the end of each sweep, plus imu.time_offset_ms on the IMU's
// clock) and radar scans in time order; each scan returns a 6-DoF pose of the vehicle body,
// stamped at the scan's earliest azimuth (the instant the deskewed cloud describes).
#pragma once

#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "tiro/core/deskew.hpp"
#include "tiro/core/imu_orientation.hpp"
#include "tiro/core/kstrongest.hpp"
#include "tiro/core/odometry_method.hpp"
#include "tiro/core/submap_store.hpp"
#include "tiro/core/tilt_filter.hpp"

namespace tiro {

enum class OrientationSource {
  kMadgwick,  ///< full 3-D attitude from gyro + accel (the paper)
  kGyroZ,     ///< heading from the body z-axis rate alone, flat otherwise (RT&R-style prior)
  kNone,      ///< no IMU: constant yaw rate from the last two estimates (radar-only)
};

/// How imu.transition_lookback_s's fit models the velocity over the lookback.
enum class TransitionFitFrame {
  kWorld,    ///< constant in the world, changed by the accelerometer's velocity change
  kVehicle,  ///< constant in the vehicle's frame, turned by the attitude (session 19)
};

struct ImuConfig {
  OrientationSource source = OrientationSource::kMadgwick;
  /// IMU stamp minus radar stamp for the same instant, ms: a sample stamped t was taken at
  /// t - time_offset_ms (positive: the IMU's stamps are late, the convention of the independent
  /// world's --imu-offset-ms). Every sample is moved back by it before use, so the IMU must be
  /// fed up to the sweep's end plus this offset. Default 0 (FoMo's radar and IMU share one clock).
  /// Left uncorrected (docs/benchmark.md, session 29), +-20 ms moved KITTI 2-D of two flat loops
  /// by at most 0.02 points, no more than the tilted runs move by chance; +100 ms cost the flat
  /// loops 0.11-0.13 points in 2-D and the independent quarry and ditch 0.3 points in 3-D.
  /// `tiro imu-offset SESSION` estimates it (within 13 ms in 9 of 10 cases on both worlds; it
  /// flagged the 10th, a ditch that hardly turns).
  /// -1000..1000.
  double time_offset_ms = 0.0;
  /// Initial static window for the gyro bias and the initial roll/pitch, seconds. Default 10
  /// (paper). 0 disables bias estimation (start from the first sample's accelerometer).
  double static_window_s = 10.0;
  /// Madgwick gain, rad/s: how fast the accelerometer may pull roll and pitch. Not given by the
  /// paper. Default 0.002. Whatever of the vehicle's own acceleration is left in the gravity
  /// reference (the along-track part comes from registered speeds up to a second old) pulls the
  /// attitude at up to this rate, while the bias-corrected gyro drifts far less: FoMo's VN-100
  /// Allan deviation gives a bias instability of 1.1e-5 rad/s and a rate random walk of
  /// 1.05e-6 rad/s/sqrt(s), 4.4e-5 rad/s after 30 min. Session 12 measured the roll/pitch error
  /// against the truth: 0.01 -> 0.002 took the pitch std from 0.33 to 0.15 deg on tiro's orange
  /// and from 0.36 to 0.11 deg in the independent ditch (docs/benchmark.md). Range 0..0.5.
  double madgwick_beta = 0.002;
  /// After an IMU gap the attitude is tested once, when the accelerometer's low-pass has
  /// settled on the samples after it (3 accel_lowpass_s): if its gravity direction (compensated
  /// as Madgwick takes it) disagrees with the bridged attitude by more than this, deg, the tilt
  /// is reset to the accelerometer's and recovers over recovery_average_s. Why: a gap is bridged
  /// by extrapolating the rates on either side, and over the foot of the 26 deg ramp of tiro's
  /// winter quarry a 2 s gap left 20 deg of pitch and 10 deg of roll, which madgwick_beta
  /// (0.11 deg/s) takes minutes to remove. One test per gap, not a standing one: where the
  /// bridge was good, a recovery only follows the vehicle acceleration the compensation missed
  /// (a gap on the ramp of the same quarry left 0.2 deg; a blind 10 s recovery at a high gain
  /// then gave 4-6 deg of pitch error at the ramp's foot). Default 3. 0.5..45.
  double recovery_tilt_deg = 3.0;
  /// Span of the recovery after a tilt reset, s. The reset takes one low-passed reading, which
  /// holds whatever vehicle acceleration the compensation missed (0.2 m/s^2 is 1.2 deg). Over
  /// this span the tilt follows the running mean of the accelerometer's gravity direction since
  /// the reset (each sample moves it by dt over the time since the reset), with the gyro alone
  /// carrying it otherwise; then madgwick_beta takes over. The offset a gap leaves is constant in
  /// the world frame while the gyro carries the attitude, and the vehicle's acceleration averages
  /// out of the mean: a speed error of 0.3 m/s over 4 s is 0.4 deg. Before, a gain of 0.1 rad/s
  /// followed the compensated accelerometer until it agreed, and that followed the jumpy
  /// along-track acceleration of the first registrations after the gap (pitch error swinging to
  /// -7 deg, then 2 deg left for 20 s). Over 2 s gaps at 6 places in each of 5 seeds of tiro's
  /// winter quarry and of the independent ditch, the rms tilt error 2-25 s after the gap went from
  /// a median of 1.72 to 0.80 deg and of 0.59 to 0.35 deg (docs/benchmark.md, session 17).
  /// Default 4 (chosen before measuring). 0 turns the recovery off (no reset either). 0..60.
  double recovery_average_s = 4.0;
  /// Tilt from the registrations, s: the window over which the registered IMU positions are
  /// fitted with p(t) = p0 + v t + (the accelerometer's double integral) + 1/2 b t^2 per
  /// horizontal axis. A tilt error of the attitude leaks gravity into the accelerometer's
  /// world-frame acceleration, 0.17 m/s^2 per degree horizontally, and b is that leak, so the
  /// attitude's up is turned by the angle it implies (less tilt_aid_min_m_s2). Then the window
  /// starts again after the correction. Why: after an IMU gap the attitude keeps 1-3 deg of tilt
  /// error (under recovery_tilt_deg it is not reset, and a reset's mean holds the acceleration
  /// the compensation missed), which madgwick_beta takes half a minute to remove. 12 s after a
  /// gap in tiro's winter quarry b was (-0.25, +0.45) m/s^2 where the truth's leak was (-0.26,
  /// +0.41), and the aid took the pitch error from -2.5 to +0.2 deg within 4 s. Alone it moved
  /// no score (36 gapped runs: median tilt error 0.59 -> 0.53 deg on tiro's quarry, KITTI 2-D
  /// 0.90 -> 0.89 %, session 23). It is on by default because it is what makes the velocity
  /// filter (velocity_gain) safe: a lasting tilt error is the acceleration bias that ran that
  /// filter away after IMU gaps, and the aid removes it (gapped runs' worst KITTI 2-D ratio to
  /// their gapless run: 6.72 with the filter alone, 2.82 with both, 3.66 with neither; session
  /// 24). 10 is the one value measured: it averages the registration jitter down to a few
  /// cm/s^2 (3 s was too noisy: 0.13 m/s^2 median error on a clean run). 0 (off) or 3..60.
  double tilt_aid_window_s = 10.0;
  /// The part of the leak the tilt aid leaves alone, m/s^2 (a dead zone: b is shortened by
  /// this much). On tiro's clean winter quarry s3 the fitted leak is off the truth's by 0.03
  /// m/s^2 (median) to 0.05 (90th percentile), every scan; the default is twice that, so that
  /// the registrations' noise alone seldom turns the attitude. Default 0.1 (0.6 deg). 0..2.
  double tilt_aid_min_m_s2 = 0.1;
  /// While the gyro bias is unknown (a moving start, before the first rest period), the part
  /// of it that would tilt the attitude without bound is learned from the accelerometer: an
  /// integral term on the angle between the attitude's up and the gravity reference beyond
  /// 3 deg (Mahony's complementary filter with a dead zone), bias rate = this x angle, rad/s per
  /// s per rad. Why: Madgwick's correction is bounded (it holds a bias up to 2 madgwick_beta,
  /// 0.004 rad/s), and a VN-100's turn-on bias is about 0.002 rad/s per axis (tiro's simulator
  /// draws it with that std), so one moving start in seven has more across gravity, and its tilt
  /// error grows by the excess for as long as the drive lasts (test
  /// Attitude.MovingStartLearnsTheTiltPartOfTheGyroBias: 18.6 deg after 300 s without it, 0 with
  /// it). The dead zone: below 3 deg the error is mostly vehicle acceleration the compensation
  /// missed, and learning from it made the moving start of tiro's winter quarry seed 3 worse
  /// (a 1 deg dead zone: KITTI 3-D 1.94 -> 3.06 %; with 3 deg 1.88 %). Default 0.001: past the
  /// dead zone, 1 deg more error learns 0.001 rad/s in a minute. The up-axis part is not
  /// observable this way. 0 = off. 0..0.1.
  double unknown_bias_gain = 0.001;
  /// Remove the vehicle's own acceleration from the accelerometer before Madgwick takes it as
  /// the gravity direction: the centripetal part (gyro x the radar-odometry velocity, in the
  /// IMU frame) and the along-track part (change of the registered speed between scans).
  /// Without it every sustained turn tilts the attitude toward the outside of the turn and
  /// every start or stop pitches it, and those roll/pitch errors integrate into height through
  /// the 6-DoF lift (independent loop seed 2: pitch error -1.4 deg for 10 s after the start,
  /// 1.8 m of height drift over 242 m). Default true; false is the paper's plain Madgwick.
  bool compensate_acceleration = true;
  /// Time constant of a first-order low-pass on the accelerometer before Madgwick, s. Chassis
  /// vibration at 10-20 Hz rotates an IMU mounted off the rotation axis: 0.1 deg at 15 Hz and
  /// 0.45 m of lever arm is ~7 m/s^2 of tangential acceleration, which swamps the gradient
  /// direction Madgwick steps along (the independent world models this; a pitch error after
  /// the start decayed over 15 s instead of 2 s). 0.1 s attenuates 15 Hz about tenfold and lags
  /// the ~1 s attitude changes of a vehicle by far less than Madgwick's own response.
  /// 0 disables. 0..1.
  double accel_lowpass_s = 0.1;
  /// Window over which the along-track acceleration is taken from the registered positions, s.
  /// Default 1: long enough to average a few centimetres of registration jitter down to
  /// ~0.1 m/s^2, short against a start or a stop (a few seconds). 0.5..5.
  double accel_window_s = 1.0;
  /// Velocity of the constant-velocity prior. 1 is the paper: the velocity registered over the
  /// last sweep. Below 1, a complementary filter: the accelerometer (rotated by the attitude,
  /// gravity removed) carries the velocity from scan to scan, and each registered velocity pulls
  /// it by this gain, the pull capped at velocity_huber_m_s of innovation (a Huber weight).
  /// Why: the registered velocity of one sweep jitters by 0.2-0.35 m/s (a few centimetres of
  /// position over 0.25 s, alternating from scan to scan), and where the tilt changes fast the
  /// radar sees ground that moves with the vehicle, so each registration finds a little less
  /// motion than there was. With the paper's prior every scan starts from the previous one's
  /// error (independent quarry winter seed 1, foot of the 26 deg climb: 0.2 m/s registered for
  /// 2 s against 1.5 m/s true), while the accelerometer shows no such deceleration.
  /// Default 0.3, chosen before measuring and not swept (session 7). It was off until session
  /// 24 because a tilt error of more than ~2 deg that lasts (after a 2 s IMU gap across the foot
  /// of a ramp) is an acceleration bias the capped pull cannot follow, and the velocity ran away
  /// (Reliability.TwoSecondImuGap...: 570-1050 %). The tilt aid (tilt_aid_window_s) now
  /// removes that bias from the attitude. With both, against the paper's prior (docs/benchmark.md,
  /// session 24): the paper protocol's Red 0.52 -> 0.49 % (7 of 11 runs better) and Orange 1.49 ->
  /// 1.46 % (8 of 9 better); over 31 sessions of both simulators KITTI 2-D medians better on the
  /// independent ditch and quarries (0.69 -> 0.61, 0.75 -> 0.69, 0.83 -> 0.70 %), equal on the
  /// loops and on tiro's quarry (0.96 %, 7 runs better, 4 worse); over 36 IMU gaps 0.90 -> 0.80 %.
  /// 1 = the paper's prior. Madgwick attitude only (gyro-prior and radar-only keep the paper's
  /// prior). 0.05..1.
  double velocity_gain = 0.3;
  /// Whose velocity the filter (velocity_gain < 1) carries. The accelerometer's velocity changes
  /// it adds are the IMU's; with false the velocity they are added to is the radar's,
  /// measured on its registered positions, which differs from the IMU's by the lever's swing
  /// (the radar is 0.66 m from the IMU in the independent world, 1.3 m on tiro's vehicle). Over
  /// the independent ditch's crest (pitch rate 1 rad/s) that put +0.4-0.5 m/s into the prior
  /// within a second. true carries the IMU's velocity (its registered positions) and turns the
  /// radar about it, as a tilt transition does. Default true since session 36, with the guard.
  /// Without the transition guard it loses the ditch (KITTI 2-D median of seeds 2, 3, 9: 0.46
  /// -> 0.62 %): the
  /// registrations over the crest stall and the too-fast prior had pulled them forward. With
  /// the guard (transition_tilt_deg 3) it keeps the ditch's 0.46 % (0.70 % with the guard
  /// alone) and takes the independent quarries 0.68 / 0.76 -> 0.40 / 0.46 % (docs/benchmark.md,
  /// session 32).
  bool velocity_at_imu = true;
  /// Innovation (registered minus IMU-carried velocity) beyond which a registration's pull is
  /// capped, m/s. Default 0.3: the registered velocity of one sweep jitters by about 0.2 m/s
  /// (a few centimetres over 0.25 s), while a real speed change the accelerometer missed grows
  /// far slower. 0 disables the cap. 0..10.
  double velocity_huber_m_s = 0.3;
  /// Largest acceleration the velocity filter believes, m/s^2: above it the attitude that
  /// removes gravity must be wrong (12 deg of tilt error gives 2 m/s^2), and the scan takes the
  /// registered velocity. A ground vehicle off-road accelerates and brakes well below it.
  /// 0.5..20.
  double velocity_max_accel_m_s2 = 2.0;
  /// Tilt transitions (the foot or the crest of a ramp): a scan whose attitude turned its up
  /// axis by more than this many degrees over the last transition_window_s takes its translation
  /// from the prior and only its heading from the registration, and the accelerometer carries
  /// the velocity through the transition from the velocity the registration had before it began.
  /// Why: while the tilt changes, the beam sweeps over the terrain and most k-strongest points
  /// are terrain intersections that move with the vehicle, so each registration finds less motion
  /// than there was (independent quarry winter seed 1, foot of the 26 deg climb out: 0.2 m/s
  /// registered for 2 s against 1.5 m/s true; the same seen on the crests). A steady ramp, however
  /// steep, does not trigger it. Unlike imu.velocity_gain, the accelerometer is trusted only for
  /// the seconds a transition lasts, so its bias cannot run away. Default 3 since session 36
  /// (0 = off; the history follows). With the
  /// Madgwick gain of 0.002, 3 deg over 1 s and transition_max_s 2.5, the KITTI 2-D medians over
  /// 3-6 seeds per kind (session 13) lead the gyro prior on every kind of both worlds but the
  /// independent summer quarry (0.64 against 0.53 %), and beat the default on every kind but
  /// orange (level) and the flat ones (equal). It stands aside while the gyro bias is unknown
  /// and while the attitude recovers from an IMU gap, and measures its velocity after the gap;
  /// even so it fails the reliability tests against the guard-on clean run (0.47 %): a 2 s gap
  /// at a ramp's foot damages the registrations that follow, and the guard carries their
  /// velocity (Reliability.TwoSecondImuGap...: 2.86 -> 8.97 %), so it stayed off;
  /// docs/benchmark.md, sessions 12-13. With transition_lookback_s 3, over 30 IMU gaps each of
  /// tiro's quarry and the independent ditch, KITTI 2-D median 1.12 and 0.69 % (1.25 and 0.69 %
  /// with gap_heading_translation_sigma_m), against the default's 0.92 and 0.85 % (session 20).
  /// The carried velocity is the IMU's, and the prediction turns the radar about the IMU through
  /// the lever. Over 27 sessions the KITTI 2-D medians are 0.65 % (tiro quarry), 0.65 % (ditch)
  /// and 0.48 % (independent quarry), against the default's 0.92, 0.69 and 0.82 % (session 22).
  /// After an IMU gap it carries without the accelerometer for transition_gap_wait_s. 0..45.
  double transition_tilt_deg = 3.0;
  /// Span over which the tilt change of transition_tilt_deg is measured, s. Default 1 (the
  /// value measured with 3 deg). 0.1..5.
  double transition_window_s = 1.0;
  /// How the velocity a transition restarts from is measured. 0: the mean of the
  /// scan-to-scan velocities over the 1.5 s before the window (session 11), each brought forward
  /// by the accelerometer. > 0: a least-squares fit of the positions registered over this many
  /// seconds before the window (those of other transitions left out) with a velocity constant in
  /// the vehicle's own frame, carried through the lookback by the attitude, s. Why a fit of
  /// positions: one sweep's velocity jitters by 0.2-0.35 m/s, and on tiro's rolling quarry floor,
  /// where transitions follow each other every 1-2 s, the pairs left between them were few and
  /// isolated (restart speeds of 0.24 and 2.75 m/s against 1.15-1.17 true, tiro quarry winter s4
  /// and s6: KITTI 2-D 3.22 and 2.57 % with the guard, 0.59 and 0.88 % without it). Why in the
  /// vehicle's frame: a lookback that spans a change of pitch sees the horizontal speed change by
  /// the cosine, and an accelerometer that brings a world velocity forward leaks gravity through
  /// any pitch error (2-6 s measured that way: up to 20 %). With the guard on, the pair mean
  /// -> 3 s, KITTI 2-D medians over 14 tiro quarries 1.15 -> 0.62 %, 7 independent ditches
  /// 0.54 -> 0.56 % and 6 independent quarries 0.64 -> 0.44 % (without the guard: 0.91, 0.80,
  /// 0.84 %; the gyro prior: 0.98, 0.96, 0.58 %); docs/benchmark.md, session 19. IMU gaps keep
  /// the pair mean. The pair mean read the registrations' catch-up
  /// after one transition as the speed before the next (one skipped scan on tiro's quarry winter
  /// s3: KITTI 2-D 1.12 -> 2.03 %). Default since session 36: 1.5 with transition_fit_frame
  /// world. Over 30 sessions of both worlds against the guard-off default (session 35), KITTI
  /// 2-D medians: independent ditch 0.56 -> 0.56 %, independent quarries 0.71 -> 0.38 % (summer)
  /// and 0.82 -> 0.45 % (winter), tiro quarry 0.90 -> 0.69 %; 22 sessions better, 4 worse (by
  /// more than 0.05 points). Over 36 IMU gaps the gapped runs are about level (0.91 -> 0.95 %),
  /// so their median ratio to the improved gapless runs rises 1.04 -> 1.25. 0 or 0.5..10.
  double transition_lookback_s = 1.5;
  /// The model of transition_lookback_s's fit. kVehicle as above. kWorld (default): per world
  /// axis p(t) = p_end + v (t - t_end) + D(t), D the accelerometer's double integral from t_end,
  /// so a speed that changes within the lookback is followed and v is the speed at its end.
  /// Why: the vehicle-frame velocity is constant over the lookback, so it returns the lookback's
  /// mean speed (tiro quarry winter s31: every transition carried 0.15-0.27 m/s slow, the speed
  /// swinging 0.6-1.6 m/s within 1-2 s). Its cost: a tilt error's gravity leak b enters v as
  /// about b T / 2 over a lookback T (0.13 m/s per degree at 1.5 s, 0.26 at 3 s; over 3 s tiro
  /// quarry winter s3 went to 2.90 %), so it wants a short lookback. docs/benchmark.md, session 35.
  TransitionFitFrame transition_fit_frame = TransitionFitFrame::kWorld;
  /// Longest a transition carries the velocity, s; then the registration takes over, and the
  /// guard does not engage again until the tilt change over transition_window_s is back under
  /// transition_tilt_deg. Why: a ramp's foot or crest keeps the guard on for 2-2.25 s (tiro's
  /// crest test; the independent ditch s4's climb and its top), but the ditch's trench (pitch
  /// +26 -> -32 -> 0 deg) kept it on for 5.5 s, and the accelerometer-carried velocity fell
  /// 0.6-0.9 m/s behind as the vehicle sped up out of it, where the registration did not stall.
  /// Default 2.5, just above the ordinary transitions. With the guard on, KITTI 2-D medians over
  /// 3-6 seeds per kind: independent ditch 1.19 -> 0.53 %, tiro quarry 1.02 -> 0.70 %, the
  /// independent quarries 0.50 -> 0.64 % (summer) and 0.65 -> 0.68 % (winter); docs/benchmark.md,
  /// session 13. 0 = no limit. 0..60.
  double transition_max_s = 2.5;
  /// For this many seconds after an IMU gap (and the recovery of a tilt reset), a transition
  /// carries the velocity it restarts from unchanged, without the accelerometer, s. Why: the tilt
  /// error a gap can leave (1-3 deg under recovery_tilt_deg) leaks 0.17 m/s^2 of gravity per
  /// degree into the accelerometer, and nothing removes it before the tilt aid's first window
  /// after the gap is in. On tiro's quarry winter s1 with a 2 s gap at 76.8 s, 2 deg of pitch
  /// error was left and the carried speed ran 1 m/s fast for 10 s (KITTI 2-D 7.03 % against
  /// 0.71 % gapless, guard and velocity_at_imu on; 1.09 % with this). Over 36 gaps
  /// (imu_gap_sweep.py, tiro quarry s1-3, independent ditch s1-3, session 33) the median went
  /// 0.97 -> 0.88 % and the worst ratio to the gapless run 9.84 -> 3.75 (the default without the
  /// guard: 0.91 %, 2.84; the guard standing aside instead: 1.12 %, 3.78). Default 10, the tilt
  /// aid's window (tilt_aid_window_s). 0..60.
  double transition_gap_wait_s = 10.0;
  /// A static window whose gyro std exceeds this (rad/s) raises a warning: it was not static.
  double max_static_gyro_std_rad_s = 0.02;
  /// Rest test on the accelerometer, largest per-axis std (m/s^2). Default 0.15: about 10x the
  /// VN-100's white noise at 200 Hz and above engine idle; driving on gravel gives > 0.3. 0.01..5.
  double max_static_accel_std_m_s2 = 0.15;
  /// The start is tested for rest after this long (s). When the gyro or the accelerometer says
  /// the vehicle is moving (a session recorded while driving), the static window is abandoned at
  /// once instead of holding the pose at the origin while the vehicle drives off: the filter
  /// starts from the accelerometer with zero gyro bias, with a warning, and the bias is taken
  /// from the first later rest period (rest_window_s at rest). Default 1; 0.2..static_window_s.
  double moving_start_check_s = 1.0;
  /// Length of a later rest period that sets the gyro bias after a moving start, s. Default 2
  /// (400 VN-100 samples: the bias to ~5e-5 rad/s). 0.5..60.
  double rest_window_s = 2.0;
  /// A step between IMU samples longer than this (s) is a gap: it is bridged by integrating the
  /// mean of the rates on either side in nominal steps, reported once per gap, and the scans
  /// that overlap it get a yaw prior widened by gap_yaw_sigma_deg_per_s for each second of gap
  /// (the gyro's heading across a gap is an extrapolation). Default 0.05 (10 samples at 200 Hz).
  double max_gap_s = 0.05;
  /// Heading uncertainty per second of IMU gap, deg/s. Default 1: a vehicle's yaw rate changes by
  /// about that much within a second or two of driving. 0.01..30.
  double gap_yaw_sigma_deg_per_s = 1.0;
  /// The scans over an IMU gap, and up to the attitude test after it (3 accel_lowpass_s), take
  /// their translation from the velocity registered before the gap and only their heading from
  /// the registration. Why: the bridged attitude misses any tilt change inside the gap (a 2 s
  /// gap at the foot of tiro's 26 deg quarry ramp: 20 deg of pitch error), and a scan deskewed
  /// and levelled with it registers wrongly. Over 2 s IMU gaps at 6 places in each of 3 seeds of
  /// tiro's winter quarry and the independent ditch (the 3 hardest turns, and 50, 90, 130 s),
  /// together with the tilt snap of recovery_tilt_deg, the median KITTI 2-D went 1.43 -> 1.23 %
  /// and 1.48 -> 1.19 %, the worst ratio to the gapless run 2.9 -> 2.2 and 15 -> 4.3
  /// (docs/benchmark.md, session 15). Default true.
  bool gap_prior_translation = true;
  /// After an IMU gap whose attitude test reset the tilt (recovery_tilt_deg), what the scans over
  /// the gap put into the submaps is undone, and the first scan after it registers to the map
  /// from before the gap (the submap nearest its tilt within submaps.fallback_radius_m) with a
  /// yaw prior widened by the gap (gap_yaw_sigma_deg_per_s) and by how far the reset turned the
  /// heading; it keeps the prior's translation. Why: those scans were levelled with an attitude up
  /// to 20 deg off, and the reset's smallest rotation turns the heading by about pitch x roll of
  /// the error it removes; the submaps they started carried both into every later registration
  /// (a 2 s gap at the foot of tiro's quarry ramp: 3.3 deg of heading error to the end of the
  /// run, KITTI 2-D 3.12 %; with this 1.3 deg and 0.69 %, clean run 1.72 %). Over 2 s gaps at 6
  /// places in each of 5 seeds of tiro's winter quarry and of the independent ditch, KITTI 2-D
  /// median 1.08 -> 1.05 % and 0.89 -> 0.85 %, 3-D 1.49 -> 1.46 % and 1.43 -> 1.33 %; on 2
  /// held-out seeds of each, 2-D 1.30 -> 0.98 %, 3-D 1.64 -> 1.45 % (docs/benchmark.md, session
  /// 18). Nothing changes where no reset happens. Default true.
  bool gap_heading_from_map = true;
  /// Translation prior of that heading registration (gap_heading_from_map), m; its divergence
  /// bound on the translation is 3x this (at least icp.max_correction_m). The scan keeps the
  /// prior's translation, but the registration solves for it with the heading. Why: held to
  /// icp.prior_sigma_m (0.1 m, one sweep of constant velocity), the offset the carry over the gap
  /// left in the prior (tenths of a metre) was absorbed as a rotation of about offset / range
  /// against a submap tens of metres back. At the foot of tiro's quarry ramp (8 starts of a 2 s
  /// gap, 43.5-44.3 s) the registration turned the heading 1.4-1.6x as far as it was off, or
  /// diverged (3 of 8), leaving it 0.7-3.5 deg off (median 2.1); with 1 m, median 1.1 deg. Over
  /// 84 gaps (6 places in each of tiro's quarry s1-7 and the independent ditch s1-7) KITTI 2-D
  /// median 0.94 -> 0.89 % (mean 1.17 -> 1.12), 3-D 1.45 -> 1.50 % (mean 1.71 -> 1.67): one
  /// registration decides, so single runs go either way (23 better, 29 worse; docs/benchmark.md,
  /// session 20). 0.1..10.
  double gap_heading_translation_sigma_m = 1.0;
  /// Online estimate of the gyro bias along the body's up axis: a Kalman filter on the heading
  /// innovation, what the registration's pairs alone say against the gyro-propagated heading
  /// (IcpResult). Why: the yaw prior holds the heading to the gyro (icp.prior_sigma_yaw_deg), so
  /// a residual bias left by the static window turns the heading steadily (tiro red summer seed
  /// 1 with the prior at 0.005 deg: 0.38 deg over 216 s; the filter held it to 0.06 deg; the
  /// default 0.02 lets the registration take out more of it alone). Default false: over three
  /// seeds per kind of both simulators (session 9) it moved the KITTI 2-D medians by less than
  /// their noise (in session 25, with the prior at 0.005, it made the ditch worse: 0.61 -> 0.71
  /// %, from a learned bias 2-3x the residual one), and it made tiro's 2 km
  /// orange runs worse in 3-D (seed 1: 1.84 -> 2.09 %), because there the innovations carry a
  /// turn-rate-proportional part that no gyro bias explains (docs/benchmark.md, session 9). Only
  /// with the Madgwick attitude, only from scans registered to a tilt-compatible submap outside
  /// IMU gaps; a later rest period (moving start) restarts the bias.
  bool online_yaw_bias = false;
  /// Gyro white noise, rad/s/sqrt(Hz): sets how well the static window knows the bias (the
  /// filter's initial uncertainty is this / sqrt(static_window_s)). Default 6.17e-5, the VN-100
  /// of FoMo (fixtures/fomo/kalibr-vectornav.yaml). 1e-6..1e-2.
  double gyro_noise_density_rad_s_sqrt_hz = 6.17e-5;
  /// Gyro bias random walk, rad/s^2/sqrt(Hz): how fast the bias wanders, the filter's process
  /// noise. Default 1.28e-6, the same Kalibr file. 1e-8..1e-3.
  double gyro_bias_walk_rad_s2_sqrt_hz = 1.28e-6;
  /// The filter's measurement model: a residual bias b gives a heading innovation of about
  /// -b x this age, s, because the submap a scan registers to was built from the scans of the
  /// last seconds (each at the gyro's heading of its time). Default 5, measured: tiro red summer
  /// seed 1, mean innovation -1.5e-4 rad against 3.3e-5 rad/s of heading drift. 0.5..60.
  double yaw_bias_innovation_age_s = 5.0;
  /// Noise of one scan's heading innovation, degrees. Default 0.02 (3.5e-4 rad, the std
  /// measured on the same run). The innovations are correlated over 10-30 scans, so this is
  /// optimistic; 0.05-0.1 were measured too (docs/benchmark.md). 0.001..1.
  double yaw_bias_innovation_sigma_deg = 0.02;
  /// Prior std of the turn-rate term of the innovation model (a fraction of the yaw rate): it
  /// takes gyro scale-factor error and the registration's own rotation shrinkage, so that a run
  /// that turns mostly one way does not read them as a bias. Default 0.005 (0.5 %: the
  /// independent world's scale-factor errors are 0.1-0.3 %). 0.0001..0.1.
  double yaw_rate_error_sigma = 0.005;
  /// Bound on the online bias estimate, rad/s: a larger heading drift is not a gyro bias.
  /// Default 0.005 (2.5x a VN-100-class turn-on bias, which the static window removes anyway);
  /// half of it is the initial std after a moving start (no static window). 0.0001..0.1.
  double yaw_bias_max_rad_s = 0.005;
  /// The radar's own rest test inside the static window: each scan is registered against the
  /// window's first scan, and a displacement beyond this (m) means the vehicle was moving (a
  /// smooth drive can keep the gyro and accelerometer under their rest thresholds). Handled as
  /// a moving start. Default 0.3 (a third of a voxel: well above the registration noise at
  /// rest, well below a second of driving at walking pace). 0.05..5.
  double max_static_radar_motion_m = 0.3;
};

/// What happens when no stored submap is within r_submap AND theta_tilt of the prediction.
/// The paper resets the velocity to zero; it does not say what the pose of that scan is.
enum class NoSubmapPolicy {
  /// The scan is not registered: its pose is the previous pose (zero velocity), velocity is
  /// reset and the scan starts a new submap. The literal reading of the paper; every such scan
  /// loses one sweep of motion (~0.3 m at 1.3 m/s), which adds up where the tilt keeps changing.
  kResetVelocity,
  /// The scan is registered against the NEAREST submap within fallback_radius_m whatever its
  /// tilt, from the constant-velocity prior, with the tilt filter (when enabled: it is off by
  /// default, TiltFilterConfig) removing the points whose height differs; it then starts a new
  /// submap at its own tilt (or distance). Falls back to kResetVelocity when no submap is that
  /// close at all.
  kNearestWithTiltFilter,
};

struct OdometryConfig {
  ImuConfig imu;
  KStrongestConfig features;
  DeskewConfig deskew;
  TiltFilterConfig tilt_filter;
  SubmapConfig submaps;
  IcpConfig icp;
  NoSubmapPolicy on_no_submap = NoSubmapPolicy::kNearestWithTiltFilter;
  /// Extrinsics (from calib/transforms.json): radar and IMU in the body frame (base_link).
  Eigen::Isometry3d T_base_radar = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_base_imu = Eigen::Isometry3d::Identity();
};

enum class ScanStatus {
  kRegistered,
  kRegistrationFailed,  ///< ICP rejected; the prior was used
  kNoSubmap,            ///< no compatible submap; new submap started from the prior
  kRegisteredFallback,  ///< no tilt-compatible submap: registered to the nearest one
  kImuNotReady,         ///< inside the static window: pose held at the start
};
const char* to_string(ScanStatus s);

struct ScanDiagnostics {
  ScanStatus status = ScanStatus::kRegistered;
  std::string failure;
  int features = 0, after_tilt_filter = 0, source_voxels = 0, submap_points = 0;
  int icp_iterations = 0, icp_correspondences = 0;
  double icp_rmse_m = 0;
  double imu_gap_s = 0;  ///< IMU gap overlapping this sweep (its yaw prior was widened), s
  double heading_correction_deg = 0;  ///< registered minus predicted heading
  double heading_innovation_deg = 0;  ///< what the pairs alone say (IcpResult)
  /// Heading rate the gyro predicted since the previous scan, deg/s (0 without an IMU). Beside
  /// the innovation it tells a clock offset: with the IMU's stamps late or early, the innovation
  /// follows the changes of this rate (RunSummary's imu_clock_correlation).
  double gyro_heading_rate_deg_s = 0;
  bool tilt_transition = false;  ///< translation from the prior: the tilt changes fast
  double yaw_bias_rad_s = 0;     ///< online gyro bias along the up axis after this scan
  /// Along-track acceleration the attitude takes out of the accelerometer after this scan
  /// (imu.compensate_acceleration; from registered positions only), m/s^2.
  double along_track_accel_m_s2 = 0;
  /// Tilt the tilt aid turned out of the attitude after this scan (imu.tilt_aid_window_s), deg.
  double tilt_aid_deg = 0;
  /// Running mean of registered minus predicted velocity, horizontal, after a scan that checks
  /// the prior (SubmapConfig::young_submap_check_s), m/s; 0 when the scan does not check it.
  double prior_error_m_s = 0;
  bool young_submap_prior = false;  ///< the translation leaned on the prior (young submap)
  int matched_submap = -1, inserted_submap = -1, submaps = 0;
  double ms_features = 0, ms_deskew = 0, ms_lookup = 0, ms_filter = 0, ms_icp = 0, ms_update = 0,
         ms_total = 0;
};

struct ScanResult {
  StampedPose pose;  ///< T_world_base at t_s (scan start)
  ScanDiagnostics diag;
};

class Odometry : public OdometryMethod {
 public:
  explicit Odometry(OdometryConfig cfg);
  void add_imu(const ImuSample& sample) override;
  ScanResult add_scan(const PolarScan& scan) override;
  std::int64_t imu_time_offset_us() const override;
  const OdometryConfig& config() const { return cfg_; }
  /// Non-fatal conditions (e.g. a static window that moved). The library never prints.
  const std::vector<std::string>& warnings() const override { return warnings_; }
  bool imu_ready() const { return imu_ready_; }
  /// Gyro bias in use: the static window's (or rest period's), the tilt part learned while it
  /// is unknown (imu.unknown_bias_gain) and the online up-axis estimate.
  Eigen::Vector3d gyro_bias() const { return bias_ + tilt_bias_ + yaw_bias_rad_s_ * up_imu_; }
  /// The IMU's orientation from the attitude filter (z up, before the registration's heading
  /// corrections), as of the latest IMU sample.
  Eigen::Quaterniond imu_attitude() const { return madgwick_.orientation(); }

 private:
  /// What the steps of one scan share, in the order the steps fill it in.
  struct ScanState {
    std::int64_t t0_us = 0;            ///< earliest azimuth: the instant the pose describes
    std::int64_t t_end_us = 0;         ///< last azimuth of the sweep
    std::vector<RadarPoint> features;  ///< k-strongest, each in the radar frame at its azimuth
    std::vector<RadarPoint> points;    ///< features deskewed into the radar frame at t0
    Eigen::Isometry3d T_pred = Eigen::Isometry3d::Identity();  ///< predicted T_world_radar(t0)
    Submap* submap = nullptr;  ///< the submap Q to register against, or none
    bool fallback = false;     ///< Q came from the nearest-whatever-tilt fallback lookup
    Eigen::Isometry3d T_sub_pred = Eigen::Isometry3d::Identity();  ///< T_pred in Q's anchor
    Eigen::Matrix3d R_tilt = Eigen::Matrix3d::Identity();          ///< roll/pitch part of q_r
    IcpResult icp;
    Eigen::Isometry3d T_est = Eigen::Isometry3d::Identity();  ///< estimated T_world_radar(t0)
    double imu_gap_s = 0;      ///< an IMU gap overlapped this sweep: its yaw prior is widened
    double yaw_sigma_deg = 0;  ///< that widened yaw prior (0: icp.prior_sigma_yaw_deg), deg
    bool after_reset = false;  ///< the first scan after a tilt reset (after_tilt_reset)
    /// Accelerometer velocity change since the previous scan (velocity filter or tilt
    /// transition only), m/s.
    Eigen::Vector3d imu_dv = Eigen::Vector3d::Zero();
    bool in_transition = false;  ///< the tilt is changing fast (imu.transition_tilt_deg)
  };
  // The paper's steps (Sec. III, Fig. 2), in its order; add_scan calls them one after another.
  void enter_transition(ScanState& s);
  void predict(ScanState& s) const;
  void deskew(ScanState& s, const Eigen::Vector3d& velocity_world_m_s) const;
  bool prior_settled(const ScanState& s) const;
  bool prior_trusted() const;
  void check_prior(const ScanState& s, ScanDiagnostics& d);
  Eigen::Vector3d predicted_radar_velocity(const ScanState& s) const;
  void after_tilt_reset(ScanState& s);
  void find_submap(ScanState& s, ScanDiagnostics& d);
  void tilt_filter(const ScanState& s, std::vector<Eigen::Vector2d>& source,
                   std::vector<double>& weights, ScanDiagnostics& d) const;
  void register_scan(ScanState& s, ScanDiagnostics& d) const;
  void lift_to_6dof(ScanState& s, ScanDiagnostics& d);
  void update_yaw_bias(const ScanState& s, const ScanDiagnostics& d, double heading_innovation_rad);
  void update_submaps(ScanState& s, ScanDiagnostics& d);
  StampedPose static_window_pose(std::int64_t t0_us) const;

  void initialise_imu();
  double static_bias_variance(double span_s) const;
  void start_yaw_bias_filter(double bias_variance, bool keep_rate_term = false);
  void initialise_moving(const StaticWindowEstimate& est, const char* cue);
  void start_imu_from_startup();
  bool radar_says_moving(const std::vector<RadarPoint>& features);
  void look_for_rest(const ImuSample& s);
  void integrate(const ImuSample& s);
  void update_along_track_accel(const Eigen::Vector3d* p_imu_world, std::int64_t t_us);
  /// Where the IMU is for a radar pose: the accelerometer's own motion is what the gravity
  /// reference removes, and a radar on a lever swings on a crest where the IMU does not.
  Eigen::Vector3d imu_position(const Eigen::Isometry3d& T_world_radar) const;
  Eigen::Vector3d imu_in_radar() const;  ///< the IMU's origin in the radar frame
  bool velocity_filter() const;
  /// The registered velocity at end_us over the lookback before it (false: too few scans):
  /// a fit of the positions (imu.transition_lookback_s) or the mean of scan pairs over 1.5 s.
  bool fitted_velocity_before(std::int64_t end_us, std::int64_t not_before_us,
                              Eigen::Vector3d& v_world) const;
  bool horizontal_accel_leak(std::int64_t end_us, std::int64_t not_before_us, double window_s,
                             Eigen::Vector2d& leak_m_s2) const;
  double aid_tilt(std::int64_t t_us);
  bool pair_velocity_before(std::int64_t end_us, std::int64_t not_before_us, bool of_imu,
                            Eigen::Vector3d& v_world) const;
  Eigen::Matrix3d R_world_base(std::int64_t t_us) const;
  /// The sweep overlaps the latest IMU gap or ends before the attitude test after it.
  bool over_gap(const ScanState& s) const;
  /// imu.gap_prior_translation: marks the scan a transition while it lies over an IMU gap.
  bool carry_over_gap(ScanState& s, bool was_in);
  bool transition_guard() const;  ///< imu.transition_tilt_deg is on (Madgwick only)
  std::int64_t accel_untrusted_until_us() const;
  /// imu.unknown_bias_gain: the tilt part of a gyro bias the static window could not see.
  void learn_tilt_bias(const Eigen::Vector3d& up_imu, const Eigen::Vector3d& gravity_imu,
                       double dt_s);
  /// The Madgwick gain for the sample at t_us; after an IMU gap it may reset the tilt.
  double recover_after_gap(std::int64_t t_us, double dt_s, const Eigen::Vector3d& up_imu,
                           const Eigen::Vector3d& gravity_imu);
  Eigen::Vector3d imu_dv_at(std::int64_t t_us) const;  ///< imu_dv_ interpolated at t_us
  Eigen::Vector3d gravity_source(const Eigen::Vector3d& gyro_rad_s,
                                 const Eigen::Vector3d& accel_m_s2) const;
  Eigen::Matrix3d R_world_base_imu(
      std::int64_t t_us) const;  ///< IMU attitude before yaw correction
  Eigen::Matrix3d R_world_radar(std::int64_t t_us) const;

  OdometryConfig cfg_;
  SubmapStore submaps_;
  std::vector<std::string> warnings_;
  // IMU state
  bool imu_ready_ = false;
  std::vector<ImuSample> startup_;
  Eigen::Vector3d bias_ = Eigen::Vector3d::Zero();
  /// Tilt part of the gyro bias learned while bias_ is unknown (imu.unknown_bias_gain), IMU frame.
  Eigen::Vector3d tilt_bias_ = Eigen::Vector3d::Zero();
  /// Online bias along up_imu_ (imu.online_yaw_bias), on top of bias_; the turn-rate term of its
  /// measurement model (not applied); their covariance.
  double yaw_bias_rad_s_ = 0;
  double yaw_rate_error_ = 0;
  Eigen::Matrix2d yaw_bias_cov_ = Eigen::Matrix2d::Zero();
  Eigen::Vector3d up_imu_ = Eigen::Vector3d::UnitZ();  ///< the body's up axis in the IMU frame
  MadgwickFilter madgwick_;
  OrientationBuffer attitude_;
  std::int64_t last_imu_us_ = 0;
  double gyro_yaw_ = 0;
  Eigen::Vector3d last_gyro_ = Eigen::Vector3d::Zero();  ///< bias-free rate of the last sample
  Eigen::Vector3d accel_lp_ = Eigen::Vector3d::Zero();   ///< low-passed specific force
  bool accel_lp_init_ = false;
  double nominal_imu_dt_s_ = 0;                     ///< last regular sample spacing
  std::int64_t gap_start_us_ = 0, gap_end_us_ = 0;  ///< the latest IMU gap
  std::int64_t previous_gap_end_us_ = 0;            ///< the end of the one before
  int gaps_ = 0;
  std::int64_t recovery_check_us_ = 0;  ///< when the attitude is tested after the gap
  bool recovery_armed_ = false;         ///< that test is still to come
  bool recovering_ = false;             ///< the tilt follows the running mean (recover_after_gap)
  std::int64_t recovery_start_us_ = 0;  ///< the tilt reset after the last gap
  std::int64_t recovery_end_us_ = 0;    ///< its end (imu.recovery_average_s)
  std::int64_t tilt_aid_us_ = 0;        ///< the last tilt correction (imu.tilt_aid_window_s)
  bool tilt_reset_ = false;       ///< the reset happened; the first scan after the gap takes it up
  double reset_heading_rad_ = 0;  ///< how far the reset turned the base's heading
  // Moving start: the gyro bias comes from the first later rest period.
  bool bias_pending_ = false;
  bool moving_checked_ = false;
  std::unique_ptr<PointIndex2D> rest_reference_;  ///< first scan of the static window
  std::vector<ImuSample> rest_block_;
  // Estimator state
  bool have_pose_ = false;
  /// Running mean of how far the registrations land from the prior, as a velocity (horizontal,
  /// world), and when it was last updated (SubmapConfig::young_submap_check_s).
  Eigen::Vector2d prior_error_mean_m_s_ = Eigen::Vector2d::Zero();
  std::int64_t prior_checked_us_ = 0;
  bool prior_checked_ = false;
  Eigen::Isometry3d T_world_radar_ = Eigen::Isometry3d::Identity();
  std::int64_t t_prev_us_ = 0;
  /// Velocity for the prior and the filter, of the point velocity_point_in_radar_.
  Eigen::Vector3d velocity_world_ = Eigen::Vector3d::Zero();
  /// The point of the vehicle velocity_world_ belongs to, in the radar frame: the radar's origin
  /// (from the registration, and over an IMU gap), or the IMU's while a tilt transition carries
  /// it (its fits measure it on the IMU's positions).
  Eigen::Vector3d velocity_point_in_radar_ = Eigen::Vector3d::Zero();
  /// Registered positions (odometry world) over the last imu.accel_window_s, for the
  /// along-track acceleration.
  std::deque<std::pair<std::int64_t, Eigen::Vector3d>> track_;
  /// Accelerometer-integrated velocity change in the odometry world (gravity removed) since
  /// the first pose, sampled at each IMU sample: for the velocity filter (imu.velocity_gain).
  std::deque<std::pair<std::int64_t, Eigen::Vector3d>> imu_dv_;
  Eigen::Vector3d imu_dv_sum_ = Eigen::Vector3d::Zero();
  /// The last sweep's registered velocity of the IMU (imu_position), for the centripetal
  /// compensation of the gravity reference and the rest test. Not the filtered velocity: that one
  /// is carried by the attitude, and the attitude by the compensation, a loop that ran away after
  /// an IMU gap.
  Eigen::Vector3d registered_velocity_world_ = Eigen::Vector3d::Zero();
  bool velocity_known_ = false;  ///< velocity_world_ came from a registration, not a reset
  /// Pose time, radar and IMU positions of the recent scans: the velocity a tilt transition
  /// (imu.transition_tilt_deg, on the IMU's) or an IMU gap (on the radar's) is carried with is
  /// measured on them.
  struct PastScan {
    std::int64_t t_us;
    Eigen::Vector3d p_radar_world, p_imu_world;
    bool in_transition;
  };
  std::deque<PastScan> past_scans_;
  bool in_transition_ = false;
  std::int64_t transition_start_us_ = 0;   ///< when the current transition began
  bool carrying_gap_ = false;              ///< the scans over an IMU gap (gap_prior_translation)
  bool transition_without_accel_ = false;  ///< imu.transition_gap_wait_s: constant velocity
  bool carry_expired_ = false;             ///< imu.transition_max_s ran out; wait for a steady tilt
  double gravity_m_s2_ = 9.80665;  ///< |specific force| at rest (static window), else standard
  /// Along-track acceleration from successive registered velocities (odometry world frame).
  Eigen::Vector3d accel_along_track_world_ = Eigen::Vector3d::Zero();
  double yaw_correction_ = 0;  ///< heading offset of the estimate w.r.t. the IMU's own yaw
  double yaw_rate_ = 0;        ///< radar-only mode: last estimated yaw rate
  int last_submap_id_ = -1;    ///< submap that received the previous scan
};

}  // namespace tiro
