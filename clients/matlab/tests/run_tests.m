function failed = run_tests()
%RUN_TESTS The MATLAB client against a real fftuned (FFTUNED: the daemon binary; ctest sets it).
%   FAILED = run_tests() starts fftuned on a free port with a fresh SQLite file, runs every test
%   below against it and stops it again (also when a test fails or the run is interrupted).
%   FAILED is the number of failed tests, 77 when FFTUNED is not set (ctest: skipped).
%
%     FFTUNED=build/release/server/fftuned octave-cli --no-history --norc --quiet \
%       --eval "cd clients/matlab/tests; exit(run_tests())"
  here = fileparts(mfilename('fullpath'));
  addpath(fullfile(here, '..'), fullfile(here, '..', 'examples'));
  binary = getenv('FFTUNED');
  if isempty(binary) || ~exist(binary, 'file')
    fprintf('skipped: FFTUNED is not set to the fftuned binary (ctest sets it)\n');
    failed = 77;
    return;
  end
  daemon = start_daemon(binary, {'--workers', '1'});  % one job at a time: the queue test needs it
  stop = onCleanup(@() stop_daemon(daemon));
  c = fftune.connect(daemon.url);
  tests = {@test_the_example_lab_loop_learns_the_move, ...
           @test_a_lab_loop_on_a_noisy_rig_is_declared_converged, ...
           @test_an_upload_that_did_not_apply_the_issue_is_refused_naming_u_ff, ...
           @test_bad_params_are_refused_naming_the_field, ...
           @test_a_pipeline_job_is_waited_for_and_its_result_read, ...
           @test_a_rig_trial_goes_up_as_json_and_as_csv_and_comes_back_the_same, ...
           @test_a_three_channel_trial_keeps_its_channels_as_columns, ...
           @test_a_one_sample_signal_is_sent_as_an_array, ...
           @test_missing_records_and_a_closed_port_raise_errors, ...
           @test_a_token_is_sent_as_the_bearer_header};
  failed = 0;
  for k = 1:numel(tests)
    name = func2str(tests{k});
    started = tic;
    try
      tests{k}(c);
      fprintf('ok   %s (%.1f s)\n', name, toc(started));
    catch err
      failed = failed + 1;
      fprintf('FAIL %s: %s [%s]\n', name, err.message, err.identifier);
      for s = err.stack(:)'
        fprintf('       at %s line %d\n', s.name, s.line);
      end
    end
  end
  fprintf('%d of %d tests failed\n', failed, numel(tests));
end

% ---- the tests ------------------------------------------------------------------------------

function test_the_example_lab_loop_learns_the_move(c)
  [state, errors] = lab_ilc(c.url, 'iterations', 5);
  check(strcmp(state.stage, 'lab'), 'stage %s', state.stage);
  check(numel(errors) == 5, '%d trials', numel(errors));
  check(errors(1) > 1e-5, 'feedback alone: tens of um, got %g m', errors(1));
  check(errors(end) < 1e-4 * errors(1), 'five trials later four decades less: %g m -> %g m', errors(1), errors(end));
  check(numel(state.history) == 5 && state.iteration == 5, '%d history entries', numel(state.history));
  % the daemon's rms of each stored trial is the one computed here from the e downloaded
  rms = [state.history.rms];
  check(max(abs(rms - errors) ./ errors) < 1e-12, 'history rms %s vs %s', mat2str(rms), mat2str(errors));
end

function test_a_lab_loop_on_a_noisy_rig_is_declared_converged(c)
  % 1 nm rms measurement noise, a 500 Hz Q filter: the error settles, and the session ends
  q = struct('type', 'gaussian', 'bandwidth_hz', 500);
  [state, errors] = lab_ilc(c.url, 'iterations', 10, 'rig_noise', 1e-9, ...
                            'session', struct('q', q, 'convergence_tolerance', 0.05));
  check(strcmp(state.status, 'converged'), 'status %s (%s)', state.status, state.status_reason);
  check(fftune.ilc_done(state), 'a converged session is done');
  check(numel(errors) < 10, 'the loop stopped at convergence, after %d trials', numel(errors));
  check(errors(end) < 1e-3 * errors(1), 'three decades less: %g m -> %g m', errors(1), errors(end));
  check(abs(errors(end) - errors(end - 1)) < 0.05 * errors(end - 1), 'the last two trials within 5 %%');
end

function test_an_upload_that_did_not_apply_the_issue_is_refused_naming_u_ff(c)
  [axis, ref] = axis_and_reference(c, 'refused');
  session = fftune.create_ilc_session(c, axis, ref, 'u_limit', 2000);
  check(isempty(session.warnings), 'warnings: %s', strjoin(session.warnings, '; '));
  first = fftune.next_feedforward(c, session);
  check(isequal(size(first.u_ff), [ref.length 1]), 'u_ff is a column of %d samples: %s', ref.length, mat2str(size(first.u_ff)));
  check(numel(first.digest) == 64 && strcmp(first.feedforward_id, sprintf('ilc-%d-0', session.id)), 'id %s', first.feedforward_id);
  [e, u_fb] = run_on_rig(c, axis, ref, first.u_ff);
  % saying nothing about what was applied: 400 naming u_ff
  err = expect_error(@() fftune.upload(c, session, e, u_fb), 'fftune:http400', 'u_ff');
  check(~isempty(strfind(err.message, first.feedforward_id)), 'the 400 names the id to send: %s', err.message);
  % another issue's id: 409 naming feedforward_id
  expect_error(@() fftune.upload(c, session, e, u_fb, 'feedforward_id', 'ilc-0-0'), 'fftune:http409', ...
               '(field: feedforward_id)');
  state = fftune.upload(c, session, e, u_fb, 'feedforward_id', first.feedforward_id);
  check(state.iteration == 1, 'iteration %d', state.iteration);
  second = fftune.next_feedforward(c, session);
  check(~strcmp(second.feedforward_id, first.feedforward_id), 'a new issue, a new id');
  check(numel(second.u_ff) == numel(e) && max(abs(second.u_ff)) > 0, 'the second issue learned something');
  % the rig ran without it: refused, nothing stored
  expect_error(@() fftune.upload(c, session, e, u_fb, 'u_ff', zeros(size(e))), 'fftune:http409', ...
               '(field: signals.u_ff)');
  % 1 % off the issue is more than the 0.1 % of its peak allowed; 0.01 % is within it
  expect_error(@() fftune.upload(c, session, e, u_fb, 'u_ff', second.u_ff * 1.01), 'fftune:http409', ...
               'signals.u_ff');
  now = fftune.get_ilc_session(c, session);
  check(now.iteration == 1, 'nothing stored by the refusals: iteration %d', now.iteration);
  [e2, u_fb2] = run_on_rig(c, axis, ref, second.u_ff);
  state = fftune.upload(c, session, e2, u_fb2, 'u_ff', second.u_ff * (1 + 1e-4));
  check(state.iteration == 2 && isnumeric(state.trial_id), 'the trial within tolerance is stored');
  trial = fftune.get_trial(c, state.trial_id);
  check(strcmp(trial.applied.feedforward_id, second.feedforward_id) && strcmp(trial.applied.digest, second.digest), ...
        'the stored trial records the issue it ran');
end

function test_bad_params_are_refused_naming_the_field(c)
  [axis, ref] = axis_and_reference(c, 'bad params');
  expect_error(@() fftune.create_ilc_session(c, axis, ref, 'u_limt', 2000), 'fftune:http400', '(field: u_limt)');
  expect_error(@() fftune.create_ilc_session(c, axis, ref), 'fftune:http400', 'u_limit');
  expect_error(@() fftune.submit_job(c, 'pipeline', 'axis_id', axis.id, 'reference_id', ref.id, 'pole_margn', 0), ...
               'fftune:http400', '(field: params.pole_margn)');
  session = fftune.create_ilc_session(c, axis, ref, 'u_limit', 2000);
  ff = fftune.next_feedforward(c, session);
  expect_error(@() fftune.upload(c, session, [1 2 3], [], 'feedforward_id', ff.feedforward_id), 'fftune:http400', ...
               '(field: signals.e)');
  expect_error(@() fftune.upload(c, session, ff.u_ff, [], 'feedforward_id', ff.feedforward_id, 'u_ff', [1 2]), ...
               'fftune:http400', 'signals.u_ff');
end

function test_a_pipeline_job_is_waited_for_and_its_result_read(c)
  [axis, ref] = axis_and_reference(c, 'jobs');
  long = fftune.create_reference(c, 'long', 'fourth_order', axis.sample_time, 'distance', 0.06, 'velocity', 0.6, ...
                                 'acceleration', 30, 'jerk', 2000, 'snap', 6e6, 'lead_in', 0.01, 'dwell', 10);
  params = struct('axis_id', axis.id, 'reference_id', long.id, 'd', [0 8], 'm', [0 8], 'n', [0 2]);
  first = fftune.submit_job(c, 'pipeline', params);  % 50 735 samples: most of a second
  params.reference_id = ref.id;
  second = fftune.submit_job(c, 'pipeline', params);  % queued behind it (fftuned runs one job at a time)
  expect_error(@() fftune.wait_job(c, second, 0), 'fftune:timeout', sprintf('job %d (pipeline) still queued', second.id));
  fftune.cancel_job(c, second);
  expect_error(@() fftune.wait_job(c, second, 60), 'fftune:jobFailed', sprintf('job %d (pipeline) cancelled', second.id));
  cancelled = fftune.wait_job(c, second, 60, false);
  check(strcmp(cancelled.status, 'cancelled'), 'check=false answers the cancelled job');
  job = fftune.wait_job(c, first, 120);
  check(strcmp(job.status, 'succeeded'), 'status %s', job.status);
  check(isfield(job.result.controller_ids, 'basis'), 'a basis controller');
  job = fftune.run_job(c, 'pipeline', params, 120);
  check(strcmp(job.status, 'succeeded') && isfield(job.result.controller_ids, 'basis'), 'run_job: %s', job.status);
  before = fftune.job_signal(c, job, 'error_no_feedforward_0');
  after = fftune.job_signal(c, job, 'error_basis+ilc_0');  % a + in the name: percent-encoded
  check(isequal(size(after.values), [ref.length 1]) && strcmp(after.name, 'error_basis+ilc_0'), 'the signal %s', after.name);
  check(rms_of(after.values) < 0.1 * rms_of(before.values), 'basis + ILC: %g m rms, feedback alone %g m', ...
        rms_of(after.values), rms_of(before.values));
  again = fftune.get_job(c, job);
  check(strcmp(again.status, 'succeeded') && again.id == job.id, 'the job read again');
end

function test_a_rig_trial_goes_up_as_json_and_as_csv_and_comes_back_the_same(c)
  axis = fftune.create_axis(c, 'upload', 'preset', 'dai-double-mass');
  ref = fftune.create_reference(c, 't', 'fourth_order', axis.sample_time, 'distance', 0.01, 'velocity', 0.1, ...
                                'acceleration', 2, 'jerk', 100, 'snap', 1e4, 'lead_in', 0.01, 'dwell', 0.05);
  sim = fftune.trial_signals(c, fftune.simulate(c, axis, ref));
  check(size(sim.e, 2) == 1 && size(sim.e, 1) == ref.length, 'e is a column of %d samples', ref.length);
  for format = {'json', 'csv'}
    t = fftune.upload_trial(c, axis, ref, struct('e', sim.e, 'u_fb', sim.u_fb), 'format', format{1}, ...
                            'applied', struct('run', 'seven'));
    check(strcmp(t.source, 'lab') && strcmp(t.applied.run, 'seven'), '%s: source %s', format{1}, t.source);
    back = fftune.trial_signals(c, t);
    check(isequal(size(back.e), size(sim.e)), '%s: %d samples back', format{1}, numel(back.e));
    check(max(abs(back.e - sim.e)) < 1e-12 * max(abs(sim.e)), '%s: e changed on the way', format{1});
    check(abs(t.metrics.rms - sqrt(mean(sim.e .^ 2))) < 1e-12 * t.metrics.rms, '%s: rms', format{1});
  end
end

function test_a_three_channel_trial_keeps_its_channels_as_columns(c)
  axis = fftune.create_axis(c, 'pkm', 'preset', 'bristow-pkm');  % 3 inputs, 3 outputs
  k = (0:199)';
  e = 1e-6 * [sin(k / 10), cos(k / 7), k / 200];  % m, one column a channel
  for format = {'json', 'csv'}
    t = fftune.upload_trial(c, axis, [], struct('e', e, 'y', zeros(size(e))), 'format', format{1});
    check(t.length == 200, '%s: length %d', format{1}, t.length);
    check(max(abs(t.metrics.rms(:)' - sqrt(mean(e .^ 2)))) < 1e-12 * max(abs(e(:))), '%s: rms per channel', format{1});
    back = fftune.trial_signals(c, t);
    check(isequal(size(back.e), [200 3]), '%s: e comes back %s', format{1}, mat2str(size(back.e)));
    check(max(abs(back.e(:) - e(:))) < 1e-12 * max(abs(e(:))), '%s: e changed on the way', format{1});
  end
end

function test_a_one_sample_signal_is_sent_as_an_array(c)
  % a 1 x 1 signal, and a number below 2.2e-16 (Octave's jsonencode writes it as 0)
  axis = fftune.create_axis(c, 'one sample', 'preset', 'dai-double-mass');
  t = fftune.upload_trial(c, axis, [], struct('e', 1.234567890123e-20, 'y', 0));
  check(t.length == 1, 'length %d', t.length);
  check(abs(t.metrics.rms - 1.234567890123e-20) < 1e-15 * 1.234567890123e-20, 'rms %g', t.metrics.rms);
end

function test_missing_records_and_a_closed_port_raise_errors(c)
  expect_error(@() fftune.get_axis(c, 987654), 'fftune:http404', 'axis 987654 does not exist');
  closed = fftune.connect('http://127.0.0.1:9', '', 'timeout', 5);
  expect_error(@() fftune.health(closed), 'fftune:connection', '127.0.0.1:9');
  h = fftune.health(c);
  check(strcmp(h.status, 'ok'), 'health: %s', h.status);
end

function test_a_token_is_sent_as_the_bearer_header(~)
  % a daemon of its own with --auth on, and a write token made for it
  binary = getenv('FFTUNED');
  dir = tempname();
  mkdir(dir);
  db = fullfile(dir, 'db');
  [rc, said] = system(sprintf('"%s" token create --user matlab --role write --storage "sqlite:%s" 2>&1', binary, db));
  check(rc == 0, 'token create: %s', said);
  lines = strsplit(strtrim(said), sprintf('\n'));
  token = strtrim(lines{end});
  daemon = start_daemon(binary, {'--auth', 'on'}, dir);
  stop = onCleanup(@() stop_daemon(daemon));
  expect_error(@() fftune.create_axis(fftune.connect(daemon.url), 'x', 'preset', 'dai-double-mass'), 'fftune:http401', '401');
  expect_error(@() fftune.get_axis(fftune.connect(daemon.url, [token 'x']), 1), 'fftune:http401', '401');
  axis = fftune.create_axis(fftune.connect(daemon.url, token), 'x', 'preset', 'dai-double-mass');
  check(strcmp(axis.created_by, 'matlab'), 'created by %s', axis.created_by);
end

% ---- helpers --------------------------------------------------------------------------------

function [axis, ref] = axis_and_reference(c, name)
  axis = fftune.create_axis(c, name, 'preset', 'dai-double-mass');
  ref = fftune.create_reference(c, 't', 'fourth_order', axis.sample_time, 'distance', 0.06, 'velocity', 0.6, ...
                                'acceleration', 30, 'jerk', 2000, 'snap', 6e6, 'lead_in', 0.01, 'dwell', 0.05);
end

function r = rms_of(x)
  r = sqrt(mean(x(:) .^ 2));
end

function check(ok, varargin)
  if ~ok
    error('test:check', varargin{:});
  end
end

function err = expect_error(f, identifier, text)
  % F must raise the error IDENTIFIER with TEXT in its message
  try
    f();
  catch err
    check(strcmp(err.identifier, identifier), 'expected %s, got %s: %s', identifier, err.identifier, err.message);
    check(~isempty(strfind(err.message, text)), 'expected "%s" in: %s', text, err.message);
    return;
  end
  error('test:check', 'expected the error %s ("%s"), none was raised', identifier, text);
end

function d = start_daemon(binary, args, dir)
  % fftuned on a free port of 127.0.0.1, its SQLite file and log in a fresh directory
  if nargin < 3
    dir = tempname();
    mkdir(dir);
  end
  d = struct('dir', dir, 'pid', -1, 'url', '');
  port_file = fullfile(dir, 'port');
  cmd = sprintf('exec "%s" serve --listen 127.0.0.1 --port 0 --port-file "%s" --storage "sqlite:%s" %s > "%s" 2>&1', ...
                binary, port_file, fullfile(dir, 'db'), strjoin(args, ' '), fullfile(dir, 'log'));
  d.pid = system(cmd, false, 'async');
  for k = 1:200
    if exist(port_file, 'file')
      port = strtrim(fileread(port_file));
      if ~isempty(port)
        d.url = ['http://127.0.0.1:' port];
        return;
      end
    end
    if waitpid(d.pid, WNOHANG) == d.pid
      error('test:daemon', 'fftuned exited: %s', fileread(fullfile(dir, 'log')));
    end
    pause(0.05);
  end
  stop_daemon(d);
  error('test:daemon', 'fftuned wrote no port in 10 s');
end

function stop_daemon(d)
  if d.pid > 0
    kill(d.pid, 15);  % SIGTERM: fftuned finishes what it answers and exits
    for k = 1:600
      if waitpid(d.pid, WNOHANG) == d.pid
        break;
      end
      pause(0.05);
    end
    if k == 600
      kill(d.pid, 9);
      waitpid(d.pid);
    end
  end
  confirm_recursive_rmdir(false, 'local');
  rmdir(d.dir, 's');
end
