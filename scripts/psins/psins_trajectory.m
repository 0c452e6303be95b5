% A perfect-IMU vehicle trajectory simulated and navigated by the PSINS toolbox, written as a
% PSINS .imu record and a rinskit truth CSV (rinskit: scripts/psins/README.md).
%
% Run from any folder, with PSINS unpacked at PSINS_ROOT (default /tmp/psins):
%   octave-cli --eval "psins_root='/tmp/psins'; ts=0.01; out='trj'; run('psins_trajectory.m')"
% Variables that may be set before the run (defaults below): psins_root, ts (sampling interval,
% s), out (file stem: OUT.imu, OUT_truth.csv, OUT_psins.txt), gq (gyro quantum, arcsec), aq
% (accelerometer quantum, ug*s with PSINS's ug = 1e-6 * glv.g0), minutes (the length; the last
% rest fills it), cruise (a scale of the cruise segments), flat (1: no climb or descent).
if ~exist('psins_root', 'var'), psins_root = '/tmp/psins'; end
if ~exist('ts', 'var'), ts = 0.01; end
if ~exist('out', 'var'), out = 'trj'; end
if ~exist('gq', 'var'), gq = 1e-5; end
if ~exist('aq', 'var'), aq = 1e-3; end
if ~exist('minutes', 'var'), minutes = 30; end
if ~exist('cruise', 'var'), cruise = 1; end  % scale of the cruise segments' durations
if ~exist('flat', 'var'), flat = 0; end      % 1: no climb or descent (level cruise instead)
addpath(psins_root);  % psinsenvi.m, which glvf calls
addpath(genpath(fullfile(psins_root, 'base')));
glvs;

% Start: 34 deg N, 108.9 deg E, 380 m (the site of rinskit's PSINS fan48 record), at rest,
% level, heading north (PSINS yaw 0).
avp0 = [[0; 0; 0]; [0; 0; 0]; [34*glv.deg; 108.9*glv.deg; 380]];
% Segments (PSINS trjsegment: durations in s, rates in deg/s, accelerations in m/s^2).
seg = trjsegment([], 'init', 0);
seg = trjsegment(seg, 'uniform', 100);              % rest
seg = trjsegment(seg, 'accelerate', 20, [], 1);     % to 20 m/s
seg = trjsegment(seg, 'uniform', 200*cruise);       % cruise north
seg = trjsegment(seg, 'coturnleft', 90, 1, [], 4);  % coordinated 90 deg turn to the west
seg = trjsegment(seg, 'uniform', 200*cruise);
if flat, seg = trjsegment(seg, 'uniform', 70);
else,    seg = trjsegment(seg, 'climb', 5, 1, [], 60); end  % 5 deg nose up, climb 113 m
seg = trjsegment(seg, 'uniform', 150*cruise);
seg = trjsegment(seg, 'coturnright', 180, 1, [], 4);% 180 deg turn to the east
seg = trjsegment(seg, 'uniform', 150*cruise);
if flat, seg = trjsegment(seg, 'uniform', 70);
else,    seg = trjsegment(seg, 'descent', 5, 1, [], 60); end  % back down 113 m
seg = trjsegment(seg, 'uniform', 200*cruise);
seg = trjsegment(seg, 'deaccelerate', 10, [], 2);   % to rest
rest = minutes*60 - sum(seg.wat(:,1));
if rest < 0, error('the segments are longer than %g min', minutes); end
seg = trjsegment(seg, 'uniform', rest);             % rest to the end
tic; trj = trjsimu(avp0, seg.wat, ts, 1); t_sim = toc;

% The record as PSINS writes it (imufile: integer counts of gq arcsec and aq ug*s, the
% rounding carried from sample to sample), then read back as any user of the file reads it.
imufile(fullfile(pwd, [out '.imu']), trj.imu, [avp0; 0], ts, [gq gq gq aq aq aq], 'psins_trajectory.m (rinskit)');
[imu, avp0f, tsf] = imufile(fullfile(pwd, [out '.imu']));

% The truth for rinskit: avp0 at t = 0, then trj.avp once a second (trj.avp(k,:) is at k*ts).
step = round(1/ts);
A = [[avp0' 0]; trj.avp(step:step:end, :)];
fid = fopen([out '_truth.csv'], 'wt');
fprintf(fid, '# truth of %s.imu, from PSINS trjsimu (psins_trajectory.m); PSINS attitude [pitch roll yaw], yaw counter-clockwise from north\n', out);
fprintf(fid, 't [s],pitch [deg],roll [deg],yaw [deg],vE [m/s],vN [m/s],vU [m/s],lat [deg],lon [deg],h [m]\n');
fprintf(fid, '%.2f,%.12f,%.12f,%.12f,%.12f,%.12f,%.12f,%.13f,%.13f,%.9f\n', ...
        [A(:,10), A(:,1:3)/glv.deg, A(:,4:6), A(:,7:8)/glv.deg, A(:,9)]');
fclose(fid);

% PSINS's own pure inertial navigation of the record read back, free vertical channel.
tic; avp = inspure(imu, avp0, 'f', 0); t_nav = toc;
err = avpcmp(avp, trj.avp);
eth = earth(avp0(7:9));
dE = err(:,8)*eth.clRNh;  dN = err(:,7)*eth.RMh;  dU = err(:,9);
hor = sqrt(dE.^2 + dN.^2);  p3 = sqrt(hor.^2 + dU.^2);
fid = fopen([out '_psins.txt'], 'wt');
for f = [1 fid]
  fprintf(f, 'PSINS %s, Octave %s, ts = %g s, %g min, cruise x%g, flat %d, quanta %g arcsec / %g ug*s\n', ...
          'trjsimu + imufile + inspure(''f'')', version, ts, minutes, cruise, flat, gq, aq);
  fprintf(f, 'gravity at the start (PSINS earth): %.10f m/s^2\n', eth.g);
  fprintf(f, 'final position error: E %.4f m, N %.4f m, U %.4f m, horizontal %.4f m, 3-D %.4f m\n', ...
          dE(end), dN(end), dU(end), hor(end), p3(end));
  fprintf(f, 'max position error: horizontal %.4f m, vertical %.4f m, 3-D %.4f m\n', ...
          max(hor), max(abs(dU)), max(p3));
  fprintf(f, 'final velocity error: E %.2e, N %.2e, U %.2e m/s; attitude %.3f %.3f %.3f arcsec\n', ...
          err(end,4), err(end,5), err(end,6), err(end,1:3)/glv.sec);
  fprintf(f, 'end of the trajectory: lat %.6f deg, lon %.6f deg, h %.3f m; max height %.3f m\n', ...
          trj.avp(end,7)/glv.deg, trj.avp(end,8)/glv.deg, trj.avp(end,9), max(trj.avp(:,9)));
  fprintf(f, 'seconds: simulation %.0f, navigation %.0f\n', t_sim, t_nav);
end
fclose(fid);
