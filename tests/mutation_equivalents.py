"""The surviving mutants of `make mutation` that are equivalent: no input tells them from
the original. Each is (module, function, the mutated line as mutmut writes it, stripped,
the reason); tests/mutation.py matches survivors by the first three."""

_REWARDS = 'cx4_suite/tasks/rewards.py'
_VALIDATION = 'cx4_suite/validation.py'
_RESULTS = 'cx4_suite/results.py'
_SWEEPS = 'cx4_suite/sweeps.py'
_SUITE = 'cx4_suite/suite.py'
_PRIMITIVES = 'cx4_suite/plans/primitives.py'
_TIMING = 'cx4_suite/plans/timing.py'
_SCENE_CHECKS = 'cx4_suite/plans/scene_checks.py'
_FSM = 'cx4_suite/fsm.py'
_SCENES = 'cx4_suite/tasks/scenes.py'
_MANIPULATION = 'cx4_suite/tasks/manipulation.py'
_EXPERTS = 'cx4_suite/tasks/experts.py'
_EXPERT_ROUTES = 'cx4_suite/tasks/expert_routes.py'
_OBSTACLES = 'cx4_suite/tasks/obstacles.py'
_DATA_BUFFER = 'cx4_suite/data_buffer.py'
_GRASP_READER = 'cx4_suite/grasp_reader.py'
_CONTACTS = 'cx4_suite/contacts.py'
_OBSERVATIONS = 'cx4_suite/tasks/observations.py'
_FOLLOWER = 'cx4_suite/follower.py'
_ACTIONS = 'cx4_suite/tasks/actions.py'
_AGENT_PLACE = 'cx4_suite/tasks/agent_place.py'
_PROFILES = 'cx4_suite/profiles.py'
_MOTION = 'cx4_suite/motion.py'
_IK = 'cx4_suite/ik.py'
_QPOS_STRIDES = "qpos is a contiguous float64 array: as_strided's default strides are its (8,)"
_WHOLE_FLOATS = ('mjData\'s float64 arrays start on float64 boundaries and nbuffer is a whole'
                 ' number of them: / 8 and // 8 give the same number')
_INDICES_RECOMPUTED = ('the indices kept per object are the indices worked out again: not'
                       ' finding them computes the same ones')
_READ_LENGTH = ('the rotation is nine floats, r[0] to r[8]: a tenth, r[9], is never read')
_LAYOUT_RECOMPUTED = ("a layout not found is made again from the object's ids: the same"
                      ' layout')
_INT_INDICES = 'a list of Python ints makes an int64 array, numpy.intp on the 64-bit platforms'
_FLOOR_Z_DROPPED = 'the height is sliced off ([:2]): the floor points are the same'
_HOLD_READS_NOTHING = ('_step_hold reads nothing of the physics (its first line deletes it): it'
                       ' makes the same command whatever it is given')
_NO_NAME = ("'' is no task's name (register_task refuses it): a lookup of it fails either way,"
            ' the entry points then loading at the next listing or lookup instead')

_SET_BY_FOLLOW_SEGMENT = ('follow_segment sets it before anything reads it (ik_failures and'
                          ' worst_ik_error read the segment\'s entries only once there is one)')
_TRAILING_ENTRY = ('one entry more at the end, which no step reaches: the counts up to each'
                   ' step are the same')
_FLOAT_POSE = ('a pose of floats makes a float64 array either way; a pose of integers gives'
               ' targets of the same values, which every reader turns into floats')
_SET_BY_FIRST_KNOT = ('the first `_next_knot` sets it before `fill` reads it: the knot ahead,'
                      ' and the fractions behind and ahead (the first of them is not read)')
_FLAT_LENGTH = ('the length of an interval of no length only keeps the division finite:'
                ' its weights are set to 1 after it')

_LEAD_BOUND = ('at exactly MAX_YAW_LEAD either branch gives the reference at that angle'
               ' from the fingers: kept as it is, or turned there from them, to rounding')
_TURNED_DROPS_Z = '_turned reads x and y of the direction and returns its own 0.0 height'
_FLOAT64_DEFAULT = "a spec's dtype None is numpy's default, float64"
_CLIP_BOUND = 'a value of exactly -1 or 1 is returned as -1.0 or 1.0 by either branch'
_PREDICT_DEFAULT = "TrackingSolver's predict defaults to True"
_SET_BY_ACTIONS_RESET = ('`reset` sets it before any step or observation reads it (the'
                         ' task resets its action mode as every episode starts)')
_FINGERS_ALIKE = ("both fingers' actuators are of one class, and the finger-travel composer"
                  ' sets both: their control ranges are equal')
_LEAD_EXACT = ('a reference exactly MAX_LEAD ahead is drawn back by a factor of 1: it stays'
               ' where it is, to rounding')
_TRUTH_ONLY = 'it is only tested for truth: None is as false as False'
_NO_JOINT_OBSERVATIONS = ('joint mode has no observations of its own: with no sizes the'
                          ' values are never read')

_COPY_READS_AGAIN = ("a copy's observer would hold copies of the original's views, never its"
                     " own physics' (a copied physics makes its views anew), so `_gather` makes"
                     ' a new one either way; a kept reading is of the same state: leaving them'
                     ' out spares copying them')
_SET_AT_EPISODE_START = ('the episode\'s start sets it before anything reads it'
                         ' (`base.Task.initialize_episode` runs `after_step` once, which gathers'
                         ' the reading; `start_episode` measures the opening)')
_READ_AGAIN = ('the reading is taken again, of the same state: the same facts, observation and'
               ' reward, only later')
_NEVER_CLOSED = ('for a friction grasp no opening passes below -inf or from at or above +inf:'
                 ' the fingers weld nothing either way')
_SHAPING_ONE_ON_SUCCESS = ("the shaping (k + r) / n is 1 exactly when the sequence succeeds: r,"
                           " the last object's reward, is 1 only on its success, and k is n - 1"
                           ' only with every earlier object placed')

_TIES_ALIKE = ('equal times give equal samples: whichever order a sort leaves them in, the'
               ' arrays are the same')
_LEFT_DEFAULT = "searchsorted's side defaults to 'left'"
_PHASES_OVERWRITE = ('the phase loop after it writes every slot between the first and the last'
                     ' bound: only the slots before the first and after the last keep these')
_TRIANGLE_BOUNDARY = ('at distance = 2 d_acc the trapezoid of no cruise and the triangle are one'
                      ' profile: t_acc = v_max / a_max = sqrt(distance / a_max), v_peak = v_max')
_TRIANGLE_OF_NOTHING = ('the triangle blend serves only a zero distance stretched to a duration'
                        ' (a_max 0): its velocity and acceleration are these times the'
                        ' distance, 0')
_MIDPOINT = ('at the midpoint both halves give the blend\'s middle, start + change / 2 or'
             ' end - change / 2, equal to rounding; smoothstep gives 0.5 exactly either way')
_SCALAR_PIECEWISE = ('_piecewise answers a scalar with the same Python floats: only the path'
                     ' to them differs')

_SEGMENT_FLOATS = ('the start and the delta enter only float arithmetic (start + fraction *'
                   ' delta, its norm): integers give the same floats')
_SAME_SAMPLE = ("a step's fraction read from the sampled list or sampled alone is the same"
                ' float: the profiles\' scalar and array paths agree')
_PAST_THE_END = ('outside 0 .. n_steps only times before the start or past the end are sampled,'
                 ' which give 0 or 1 at any scale of the step (the control step is under 1 s)')
_KNOT_ON_REACH = ('a fraction exactly at the reach is a knot exactly at the spacing: either'
                  ' side of it is within the follower\'s interpolation tolerance (no segment'
                  ' of the tests lands on it)')
_LAST_STEP = 'at the last step the loop stops where it starts: the same knot and fraction'

_ARM_LEADS = ("the arm's joints lead the dofs (Physics refuses a model where they do not):"
              ' its first dof is 0, so a range or slice from 0 is the one from it')
_PEDESTAL = ('body 1 is the pedestal (base_link), which carries no dof: stopping before it'
             ' finds the same dofs')
_SET_BEFORE_READ = ('a solve or step sets it before anything reads it (every user resets the'
                    ' solver, or solves, first)')
_AT_THRESHOLD = ('at exactly the threshold either side gives the same: a ratio equal to it'
                 ' (no state of the tests lands there), or a damping at its bound, which'
                 ' min() and max() keep there')
_ANY_NEGATIVE = 'numpy infers the size of a dimension given as any negative number'
_RANGE_FLOATS = "the model's joint ranges are float64 already"
_UNIT_RECOMPUTED = 'the unit axis is worked out again each step: the same unit'
_TOLERANCE_EXACT = 'an error exactly at its tolerance: no state of the tests lands there'
_NOT_FINITE_EITHER = ('a sum and a difference of two errors are both finite, or both not'
                      ' (inf - inf is nan)')
_THREE_UNITS = 'three recent units kept instead of two: the same units are returned'
_FALSY_FACTORED = "`factored` is only tested for truth: None is as false as False"
_HIGH_EXCLUSIVE_NONE = 'high_inclusive is only tested for truth: None excludes 1 as False does'
_PUSH_AT_MARGIN = ('at exactly the margin the push is 0 ((LIMIT_MARGIN - normalised) is 0):'
                   ' adding it or not is the same')

_BATCH_DTYPE = ('batch reads its rows through .tolist(), which gives the same Python numbers'
                ' for an array of any real dtype, and its one caller (compute_reward, through'
                " gym's _goals) hands it float arrays already")
_FLOAT_FAST_PATH = ('the fast path for a float: the general path after it answers the same for'
                    ' every float')
_IMPORT_TIME = ('it runs once, as the module is imported, before mutmut chooses the mutant a'
                ' test process runs: no test sees it (a registry of None would fail every'
                ' from_dict of the primitive)')
_EVERY_KIND_HAS_FIELDS = ('every primitive has a field (pick and place an object, move_to a'
                          ' position, retreat a height, wait seconds): the "none" is never shown')
_START_AS_FLOATS = ('the start is only subtracted from and handed to motion.Segment with the'
                    ' difference: an integer start gives the same floats and steps')
_SPEED_UP_NEVER_BINDS = ('the speed gained from the tool\'s own is at least ACCELERATION *'
                         ' SPEED_UP_TIME = 0.1 m/s, CRUISE_SPEED itself: the cruise binds'
                         ' first, with the term or without it, or with a larger one')
_UNIT_ACCELERATION = 'ACCELERATION is 1.0 m/s^2: 2.0 / ACCELERATION is 2.0 * ACCELERATION'
_ROUTES_RECOMPUTED = ('the routes are a function of the plan, the params, start_layout and'
                      ' start_tool, which the task sets together as each episode starts:'
                      ' computing them again from the same layout gives the same routes')
_FROMTO_UNREAD = ('fromto is an output of mj_geomDistance (the nearest points) that check_start'
                  ' never reads, and mj_geomDistance takes None for it')
_CORNERS_SYMMETRIC = ('the corners run over every sign of each axis (+1 and -1): the set of'
                      ' points is the same')
_ALLOW_NAN_NONE = ('json.dumps refuses NaN and the infinities unless allow_nan is true: None'
                   ' refuses them as False does')
_SUPPORT_IS_AN_OBJECT = ("the support (the stack's base_cube, made by add_object) is one of the"
                         " objects: its geoms are among physics.object_geom_ids, which the"
                         ' check measures already')
_SAMPLES_FLOATS = ('the points are made by float arithmetic (fraction * (end - start)) whatever'
                   ' the dtype: an integer start or end gives the same points')
_SET_ON_ENTER = ('__enter__ sets it before any use: open_output gives the descriptor and'
                 ' whether it made the file, and _check sets the size')

_NON_PICK_GRASP = ("a stage's grasp is read only as APPROACH is entered (`_advance`), a pick's"
                   ' state, whose stage always has a strategy')
_DONE_STEPS = ("DONE's step count is never read: DONE holds (`_step_hold`); only dwells, waits"
               ' and grips count their steps')
_SET_BY_RESET = ('`reset` sets it before any step reads it (a machine commands nothing before'
                 ' its first reset)')
_FALSY = '`_watching` is only tested for truth (`if self._watching`): None is as false as False'
_SET_BY_GRASP = ('the GRASP step sets it before PLACE and the lift read it, and a plan places'
                 ' nothing it has not picked (`plans.Plan` refuses it)')
_SET_BY_MOTION = "each motion's first step sets it before the step reads it"
_AFTER_GRASP = ('GRASP is followed by DWELL_C, which needs nothing of the physics to enter'
                " (only a later pick's APPROACH reads it)")
_PAST_THE_GRIP = ("an entry past the grip's last step is never read: GRASP reads"
                  ' min(step, grip), RELEASE ends at step grip')
_RESET_READS_NOTHING = ('neither grasp strategy reads the physics to reset (the weld has no'
                        ' state, the friction grasp forgets its last opening)')

_SET_UP_FIRST = ('`set_up` sets it before any episode: `common.environment` sets the task up'
                 ' before it makes the environment')
_EPISODE_FIRST = "each episode's `initialize_episode` sets it before anything reads it"
_SYMMETRIC_FINGERS = ("the two fingers' joint ranges are the same (the gripper is symmetric:"
                      ' both joints take one default class in the XML)')

EQUIVALENTS = (
    (_REWARDS, 'batch',
     'achieved, desired = np.asarray(achieved, dtype=None), np.asarray(desired, dtype=float)',
     _BATCH_DTYPE),
    (_REWARDS, 'batch',
     'achieved, desired = np.asarray(achieved, ), np.asarray(desired, dtype=float)',
     _BATCH_DTYPE),
    (_REWARDS, 'batch',
     'achieved, desired = np.asarray(achieved, dtype=float), np.asarray(desired, dtype=None)',
     _BATCH_DTYPE),
    (_REWARDS, 'batch',
     'achieved, desired = np.asarray(achieved, dtype=float), np.asarray(desired, )',
     _BATCH_DTYPE),
    (_REWARDS, 'gaussian_tolerance', 'if x < upper:',
     'at x == upper the formula gives exp(-0) = 1.0, what the bound returns'),
    (_VALIDATION, 'duration',
     "nearest = ' or '.join(f'{t:g}' for t in (below, above) if (t >= 0 or allow_zero) and"
     ' t <= high)',
     'without allow_zero a duration under one step is refused as out of range first, so the'
     ' nearest duration below is a whole step or more, never 0'),
    (_VALIDATION, 'finite_number',
     'if type(None) is float:  # the common case, without the checks below', _FLOAT_FAST_PATH),
    (_VALIDATION, 'real_scalar',
     'if type(None) is float:  # the common case, without the check of the type',
     _FLOAT_FAST_PATH),
    (_VALIDATION, 'is_real', 'return type(None) is float or (',
     'a float is a numbers.Real and not a bool: the rest of the expression answers True for it'),
    (_VALIDATION, 'real_array', 'array = array.astype(None, copy=False)',
     "numpy's astype(None) is astype(float64)"),
    (_VALIDATION, 'real_array', 'array = array.astype(np.float64, copy=None)',
     'copy=None copies only where the dtype changes, as copy=False does'),
    (_RESULTS, 'Writer.__enter__', 'self.path, append=True, flags=os.O_RDWR | os.O_APPEND)',
     "'out' is open_output's default parameter name"),
    (_RESULTS, 'Writer.__init__', 'self.path = outputs.check(path, append=True)',
     "'out' is outputs.check's default parameter name"),
    (_RESULTS, 'Writer.__init__', 'self._descriptor = ""', _SET_ON_ENTER),
    (_RESULTS, 'Writer.__init__', 'self._created = None', _SET_ON_ENTER),
    (_RESULTS, 'Writer.__init__', 'self._created = True', _SET_ON_ENTER),
    (_RESULTS, 'Writer.__init__',
     'self._size = None  # bytes in the file once the repairs due are made', _SET_ON_ENTER),
    (_RESULTS, 'Writer.__init__',
     'self._size = 1  # bytes in the file once the repairs due are made', _SET_ON_ENTER),
    (_RESULTS, 'Writer.write',
     "raise OSError(f'only {written} of {len(line)} bytes of the line were written')",
     "the message is the same (_file_error takes the error's strerror, or its text where it"
     ' has none) and its errno is None either way'),
    (_RESULTS, '_is_torn', 'return True',
     'an empty last line is what content ending in a newline leaves, and _parse returns'
     ' (records, 0) for it whether or not it counts as torn'),
    (_SWEEPS, '_hand_out', 'while in_flight <= IN_FLIGHT:',
     'with IN_FLIGHT runs in flight the next task may carry none (min(..., IN_FLIGHT -'
     ' in_flight) is 0): its islice is empty and the loop ends there either way'),
    (_SWEEPS, '_run_all', 'break',
     "a lost task's future is popped either way; the done futures after it are found done"
     ' again by the next wait, in the same submit order, before any submitted since'),
    (_SWEEPS, '_run_all',
     'if len(records) <= len(task_runs):  # a run raised: it and those after it go out again',
     'with every record back, the runs sent again are task_runs[len(records):], none: the'
     ' chain is the same runs'),
    (_SWEEPS, 'stream', 'outputs.check(out, append=True)',
     "'out' is outputs.check's default parameter name"),
    (_SUITE, 'load',
     'f\'domain {domain_name!r} does not exist; available: {"XX, XX".join(_DOMAINS)}\')',
     '_DOMAINS holds one domain, cx4: a join of one name has no separator'),
    (_SUITE, 'Tasks.__init__', 'self._entry_points_loaded = None',
     'None is false, as False is: the entry points load at the first listing either way'),
    (_SUITE, 'Tasks.__init__', 'self._adding = ""  # the name `put` is adding', _NO_NAME),
    (_SUITE, 'Tasks.put', 'self._adding = ""', _NO_NAME),
    (_PRIMITIVES, '_register', '_PRIMITIVES[cls.name] = None', _IMPORT_TIME),
    (_PRIMITIVES, 'from_dict', 'f\' {", ".join(fields) or "XXnoneXX"}\', entry)',
     _EVERY_KIND_HAS_FIELDS),
    (_PRIMITIVES, 'from_dict', 'f\' {", ".join(fields) or "NONE"}\', entry)',
     _EVERY_KIND_HAS_FIELDS),
    (_TIMING, 'planned_steps', 'previous = np.asarray(start, dtype=None)', _START_AS_FLOATS),
    (_TIMING, 'planned_steps', 'previous = np.asarray(start, )', _START_AS_FLOATS),
    (_FSM, 'Machine._step_timed', 'return self._step_hold(None)', _HOLD_READS_NOTHING),
    (_FSM, 'Machine.__init__',
     'strategy = ""', _NON_PICK_GRASP),
    (_FSM, 'Machine.__init__',
     'self._stages.append(_Stage(DONE, None, None, None))', _DONE_STEPS),
    (_FSM, 'Machine.__init__',
     'self._stages.append(_Stage(DONE, None, 1, None))', _DONE_STEPS),
    (_FSM, 'Machine.__init__',
     'self._closing = self._opening = None', _SET_BY_RESET),
    (_FSM, 'Machine._advance',
     'self._watching = None', _FALSY),
    (_FSM, 'Machine._clear',
     'self._watching = None  # whether a held object may be lost:'
     ' from its grasp to its RELEASE', _FALSY),
    (_FSM, 'Machine._clear',
     'self._grasp_offset = ""', _SET_BY_GRASP),
    (_FSM, 'Machine._clear',
     'self._grasp_heights = ""', _SET_BY_GRASP),
    (_FSM, 'Machine._clear',
     'self._finger_axis = ""', _SET_BY_RESET),
    (_FSM, 'Machine._clear',
     'self._commanded_values = ""  # of the current motion\'s steps, as lists', _SET_BY_MOTION),
    (_FSM, 'Machine._clear',
     'self._gripper = ""  # m, the fingers\' target: the open'
     ' width from `reset` on', _SET_BY_RESET),
    (_FSM, 'Machine._enter',
     'self._watching = None', _FALSY),
    (_FSM, 'Machine._step_grasp',
     'self._advance(None)', _AFTER_GRASP),
    (_FSM, 'Machine.reset',
     'for k in range(grip + 2)]', _PAST_THE_GRIP),
    (_FSM, 'Machine.reset',
     'self._opening = [open_width * trajectory.smoothstep(k /'
     ' grip) for k in range(grip + 2)]', _PAST_THE_GRIP),
    (_FSM, 'Machine.reset',
     'strategy.reset(None)', _RESET_READS_NOTHING),
    (_FSM, 'Machine._step_grasp', 'return self._step_hold(None)', _HOLD_READS_NOTHING),
    (_FSM, 'Machine._step_grasp',
     'return self._step_hold(None)._replace(activate_weld=self.grasp.welds)', _HOLD_READS_NOTHING),
    (_FSM, 'Machine._step_release', 'command = self._step_hold(None)', _HOLD_READS_NOTHING),
    (_SCENE_CHECKS, '_check_names', 'break',
     "'on' is the last of the fields ('object', 'on'): leaving the loop there skips nothing"),
    (_SCENES, '_Region.__init__', 'key=lambda entry: (entry[1], entry[1]))',
     'the sort is stable and the points come in order of radius: points of one angle keep'
     ' that order, as the key (angle, radius) puts them'),
    (_SCENES, '_Region.__init__',
     'self.grid = np.array([model.workspace_point(radius, angle, 1.0)[:2]', _FLOOR_Z_DROPPED),
    (_SCENES, 'scene_points', 'return [model.workspace_point(radius, angle, 1.0)[:2]',
     _FLOOR_Z_DROPPED),
    (_SCENES, 'scene_corners', 'return [model.workspace_point(radius, angle, 1.0)[:2]',
     _FLOOR_Z_DROPPED),
    (_MANIPULATION, 'PickPlaceTask.__init__',
     'self._ik = ""', _SET_UP_FIRST),
    (_MANIPULATION, 'PickPlaceTask.__init__',
     'self._weld_data = ""', _SET_UP_FIRST),
    (_MANIPULATION, 'PickPlaceTask.__init__',
     'self._goals = ""', _SET_UP_FIRST),
    (_MANIPULATION, 'PickPlaceTask.__init__',
     'self._variation = ""', _SET_UP_FIRST),
    (_MANIPULATION, 'PickPlaceTask.__init__',
     'self.start_layout = ""  # the episode\'s `geometry.Layout` as it starts', _EPISODE_FIRST),
    (_MANIPULATION, 'PickPlaceTask.__init__',
     'self.start_tool = ""  # m, the tool point as the episode starts', _EPISODE_FIRST),
    (_MANIPULATION, 'PickPlaceTask.__init__',
     'self._furthest = None  # the furthest placement under way so far', _EPISODE_FIRST),
    (_MANIPULATION, 'PickPlaceTask.__init__',
     'self._furthest = 1  # the furthest placement under way so far', _EPISODE_FIRST),
    (_MANIPULATION, 'PickPlaceTask.__init__',
     'self._moved = None  # placement index -> (s, object being placed) when found undone',
     _EPISODE_FIRST),
    (_MANIPULATION, 'PickPlaceTask.__init__',
     'self._watched_state = ""', _EPISODE_FIRST),
    (_MANIPULATION, 'PickPlaceTask.__init__',
     "self.resting = None  # each placement's `RestingPlace` (this episode's, once one runs)",
     _SET_UP_FIRST),
    (_MANIPULATION, 'PickPlaceTask.open_width',
     'return float(physics.finger_joint_range[1][1])', _SYMMETRIC_FINGERS),
    (_EXPERTS, 'lead_target',
     'wanted = min(CRUISE_SPEED, math.sqrt(2.0 * ACCELERATION * distance))',
     _SPEED_UP_NEVER_BINDS),
    (_EXPERTS, 'lead_target',
     'wanted = min(CRUISE_SPEED, speed + ACCELERATION / SPEED_UP_TIME,', _SPEED_UP_NEVER_BINDS),
    (_EXPERTS, 'lead_target', 'math.sqrt(2.0 / ACCELERATION * distance))', _UNIT_ACCELERATION),
    (_EXPERTS, 'reference_step',
     'step = min(REFERENCE_SPEED, math.sqrt(2.0 / ACCELERATION * distance)) *'
     ' common.CONTROL_TIMESTEP', _UNIT_ACCELERATION),
    (_EXPERT_ROUTES, 'check_followable', 'and index >= last_place):',
     'the primitive at last_place is a Place, never a MoveTo: index == last_place refuses'
     ' nothing either way'),
    (_EXPERTS, 'PickPlaceExpert.__init__', 'self._layout = self._routes = ""',
     "start_layout is a geometry.Layout, never '': the first _route computes the routes either"
     ' way'),
    (_EXPERTS, 'PickPlaceExpert._route', 'self._layout = None', _ROUTES_RECOMPUTED),
    (_EXPERTS, 'PickPlaceExpert.decide',
     "fingers = observation['joint_velocities'][6:9].tolist()",
     'joint_velocities holds the six arm joints and the two fingers (8 entries): [6:9] is'
     ' [6:8]'),
    (_EXPERTS, 'PickPlaceExpert.decide',
     'via = self._routed and expert_routes.route_target(self._route(index, None), tool)',
     'None is false, as False is: _route gives the approach route either way'),
    (_RESULTS, 'Writer.write', 'allow_nan=None).encode() + NEWLINE', _ALLOW_NAN_NONE),
    (_SWEEPS, '_value_key',
     'return json.dumps(_canonical(results.json_form(value)), sort_keys=True, allow_nan=None)',
     _ALLOW_NAN_NONE),
    (_OBSTACLES, 'check_start', 'fromto = None', _FROMTO_UNREAD),
    (_OBSTACLES, 'check_start', 'None)', _FROMTO_UNREAD),
    (_OBSTACLES, 'gripper_extent',
     'point = raw_data.geom_xpos[geom] + rotation @ (centre_local - half_local * corner) - tool',
     _CORNERS_SYMMETRIC),
    (_OBSTACLES, 'gripper_extent',
     'point = raw_data.geom_xpos[geom] + rotation @ (centre_local + half_local / corner) - tool',
     'a corner sign is +1 or -1, by which dividing is multiplying'),
    (_OBSTACLES, 'gripper_extent',
     'point = raw_data.geom_xpos[geom] - rotation @ (centre_local + half_local * corner) - tool',
     "the gripper's geoms (palm_geom and the fingers' geoms of xml/) are boxes, whose bounding"
     ' box MuJoCo centres on the geom (geom_aabb centre 0): the corners negated are the same'
     ' corners'),
    (_OBSTACLES, 'check_start', 'body = None', _SUPPORT_IS_AN_OBJECT),
    (_OBSTACLES, 'check_start', 'others += [int(g) for g in np.flatnonzero(None)]',
     _SUPPORT_IS_AN_OBJECT),
    (_OBSTACLES, '_descends', 'while body > 1:',
     'body 1 is base_link, the root of the arm, never the gripper asked about: its step'
     ' answers False either way'),
    (_OBSTACLES, '_samples', 'start, end = np.asarray(start, None), np.asarray(end, float)',
     _SAMPLES_FLOATS),
    (_OBSTACLES, '_samples', 'start, end = np.asarray(start, ), np.asarray(end, float)',
     _SAMPLES_FLOATS),
    (_OBSTACLES, '_samples', 'start, end = np.asarray(start, float), np.asarray(end, None)',
     _SAMPLES_FLOATS),
    (_OBSTACLES, '_samples', 'start, end = np.asarray(start, float), np.asarray(end, )',
     _SAMPLES_FLOATS),
    (_SCENES, '_Region.next_point',
     'draws = DRAWS_PER_POINT if np.count_nonzero(free) > MIN_FREE * len(free) else 0',
     'the grid holds 325 points: an eighth of it is 40.625, which no count of points equals'),
    (_DATA_BUFFER, 'DataBuffer.__init__',
     'self._view = np.lib.stride_tricks.as_strided(raw_data.qpos, shape=(end,), strides=None,',
     _QPOS_STRIDES),
    (_DATA_BUFFER, 'DataBuffer.__init__',
     'self._view = np.lib.stride_tricks.as_strided(raw_data.qpos, shape=(end,), writeable=False)',
     _QPOS_STRIDES),
    (_DATA_BUFFER, 'DataBuffer.__init__', 'writeable=None)',
     'as_strided makes the view read-only when writeable is false, and None is false'),
    (_DATA_BUFFER, 'DataBuffer._offset',
     'or offset / 8 + array.size > self._raw_data.nbuffer // 8):', _WHOLE_FLOATS),
    (_DATA_BUFFER, 'DataBuffer._offset',
     'or offset // 8 + array.size > self._raw_data.nbuffer / 8):', _WHOLE_FLOATS),
    (_GRASP_READER, 'GraspReader._between', 'r = values[9:19]', _READ_LENGTH),
    (_GRASP_READER, 'GraspReader._read_indices', '+ buffer.row(\'geom_xpos\', right_pad), dtype=None)',
     _INT_INDICES),
    (_GRASP_READER, 'GraspReader._read_indices', '+ buffer.row(\'geom_xpos\', right_pad), )',
     _INT_INDICES),
    (_GRASP_READER, 'GraspReader._touching',
     'if (px - ox) ** 2 + (py - oy) ** 2 + (pz - oz) ** 2 < reach * reach:',
     'the reach has REACH_SLACK in it: a pad exactly at it is 1% beyond where any contact'
     ' can come from, so reading the contact list there or not gives the same answer'),
    (_GRASP_READER, 'GraspReader.indices', 'indices = None', _INDICES_RECOMPUTED),
    (_GRASP_READER, 'GraspReader.indices', 'indices = self._indices.get(None)',
     _INDICES_RECOMPUTED),
    (_CONTACTS, 'obstacle_contacts', 'if not count and not obstacles:',
     'the early return saves the loop only: with no contacts, or no obstacles for a contact to'
     ' be with, the loop finds none either'),
    (_CONTACTS, 'pad_contacts', 'if -distances[index] >= depth:',
     'a penetration equal to the deepest so far leaves the deepest as it is'),
    (_OBSERVATIONS, 'PickPlaceObservations._layout', 'layout = None', _LAYOUT_RECOMPUTED),
    (_OBSERVATIONS, 'PickPlaceObservations._layout', 'layout = self._layouts.get(None)',
     _LAYOUT_RECOMPUTED + ' (observe is always given a name: facts.name)'),
    (_OBSERVATIONS, 'Layout.__init__', 'dtype=None)', _INT_INDICES),
    (_OBSERVATIONS, 'Layout.__init__', ')', _INT_INDICES),
    (_OBSERVATIONS, 'Layout.__init__',
     '+ [1] * (offset - sum(len(indices) for _, indices in read)),',
     'the computed entries are written over whatever the take put there'),
    (_FOLLOWER, 'IkFollower.__init__',
     'self._rows = ""  # the current segment\'s joint targets, a row (a view) for each step',
     _SET_BY_FOLLOW_SEGMENT),
    (_FOLLOWER, 'IkFollower.__init__',
     'self._failures = ""  # of its solves that did not converge, up to each step',
     _SET_BY_FOLLOW_SEGMENT),
    (_FOLLOWER, 'IkFollower.__init__',
     'self._worst = ""  # of its solves\' remaining position errors (m), up to each step',
     _SET_BY_FOLLOW_SEGMENT),
    (_FOLLOWER, 'IkFollower.__init__', 'self._reached = None  # the last step of it commanded',
     _SET_BY_FOLLOW_SEGMENT),
    (_FOLLOWER, 'IkFollower.__init__', 'self._reached = 1  # the last step of it commanded',
     _SET_BY_FOLLOW_SEGMENT),
    (_FOLLOWER, 'IkFollower.follow_segment',
     'failures = np.zeros(segment.n_steps + 2, dtype=int)', _TRAILING_ENTRY),
    (_FOLLOWER, 'IkFollower.follow_segment', 'errors = np.zeros(segment.n_steps + 2)',
     _TRAILING_ENTRY),
    (_FOLLOWER, 'IkFollower.reset', 'self.joints = np.array(joints, dtype=None)', _FLOAT_POSE),
    (_FOLLOWER, 'IkFollower.reset', 'self.joints = np.array(joints, )', _FLOAT_POSE),
    (_FOLLOWER, '_Knots.__init__', 'self._knot = None', _SET_BY_FIRST_KNOT),
    (_FOLLOWER, '_Knots.__init__', 'self._knot = 1', _SET_BY_FIRST_KNOT),
    (_FOLLOWER, '_Knots.__init__',
     'self._fractions = (1.0, 0.0)  # of the knots behind and ahead', _SET_BY_FIRST_KNOT),
    (_FOLLOWER, '_Knots.fill', 'length[flat] = None', _FLAT_LENGTH),
    (_FOLLOWER, '_Knots.fill', 'length[flat] = 2.0', _FLAT_LENGTH),
    (_ACTIONS, '_led',
     'if -MAX_YAW_LEAD < angle <= MAX_YAW_LEAD:',
     _LEAD_BOUND),
    (_ACTIONS, '_led',
     'if -MAX_YAW_LEAD <= angle < MAX_YAW_LEAD:',
     _LEAD_BOUND),
    (_ACTIONS, '_led',
     'return _turned((ax / norm, ay / norm, 1.0), math.copysign(MAX_YAW_LEAD, angle))',
     _TURNED_DROPS_Z),
    (_ACTIONS, '_spec',
     'return specs.BoundedArray((size,), None, -np.ones(size), np.ones(size),',
     _FLOAT64_DEFAULT),
    (_ACTIONS, '_unit_clip',
     'return -1.0 if value < -1.0 else 1.0 if value >= 1.0 else value',
     _CLIP_BOUND),
    (_ACTIONS, '_unit_clip',
     'return -1.0 if value <= -1.0 else 1.0 if value > 1.0 else value',
     _CLIP_BOUND),
    (_ACTIONS, 'EndEffectorDeltaActions.__init__',
     ')',
     _PREDICT_DEFAULT),
    (_ACTIONS, 'EndEffectorDeltaActions.__init__',
     'self.reference = None',
     _SET_BY_ACTIONS_RESET),
    (_ACTIONS, 'EndEffectorDeltaActions.__init__',
     'self.reference = [1.0, 0.0, 0.0]',
     _SET_BY_ACTIONS_RESET),
    (_ACTIONS, 'EndEffectorDeltaActions.__init__',
     'self.reference = [0.0, 1.0, 0.0]',
     _SET_BY_ACTIONS_RESET),
    (_ACTIONS, 'EndEffectorDeltaActions.__init__',
     'self.reference = [0.0, 0.0, 1.0]',
     _SET_BY_ACTIONS_RESET),
    (_ACTIONS, 'EndEffectorDeltaActions.__init__',
     'self.finger_reference = None',
     _SET_BY_ACTIONS_RESET),
    (_ACTIONS, 'EndEffectorDeltaActions.__init__',
     'self.finger_reference = (2.0, 0.0, 0.0)',
     _SET_BY_ACTIONS_RESET),
    (_ACTIONS, 'EndEffectorDeltaActions.__init__',
     'self.finger_reference = (1.0, 1.0, 0.0)',
     _SET_BY_ACTIONS_RESET),
    (_ACTIONS, 'EndEffectorDeltaActions.__init__',
     'self.finger_reference = (1.0, 0.0, 1.0)',
     _SET_BY_ACTIONS_RESET),
    (_ACTIONS, 'EndEffectorDeltaActions.__init__',
     'self._unsolved = None',
     _SET_BY_ACTIONS_RESET),
    (_ACTIONS, 'EndEffectorDeltaActions.__init__',
     'self._unsolved = False',
     _SET_BY_ACTIONS_RESET),
    (_ACTIONS, 'EndEffectorDeltaActions.__init__',
     'self.travel = float(physics.model.actuator_ctrlrange[physics.finger_actuator_ids[1], 1])',
     _FINGERS_ALIKE),
    (_ACTIONS, 'EndEffectorDeltaActions.apply',
     'if distance >= MAX_LEAD:',
     _LEAD_EXACT),
    (_ACTIONS, 'EndEffectorDeltaActions.apply',
     'self._unsolved = None',
     _TRUTH_ONLY),
    (_ACTIONS, 'JointActions.__init__',
     'self.travel = float(ranges[physics.finger_actuator_ids[1], 1])',
     _FINGERS_ALIKE),
    (_ACTIONS, 'JointActions.observations',
     'return _observations(self.observation_sizes, None)',
     _NO_JOINT_OBSERVATIONS),
    (_AGENT_PLACE, 'AgentPickPlace.__getstate__',
     "for name in ('XX_observerXX', '_step', '_observed'):",
     _COPY_READS_AGAIN),
    (_AGENT_PLACE, 'AgentPickPlace.__getstate__',
     "for name in ('_OBSERVER', '_step', '_observed'):",
     _COPY_READS_AGAIN),
    (_AGENT_PLACE, 'AgentPickPlace.__getstate__',
     "for name in ('_observer', '_step', 'XX_observedXX'):",
     _COPY_READS_AGAIN),
    (_AGENT_PLACE, 'AgentPickPlace.__getstate__',
     "for name in ('_observer', '_step', '_OBSERVED'):",
     _COPY_READS_AGAIN),
    (_AGENT_PLACE, 'AgentPickPlace.__getstate__',
     'state.pop(None, None)',
     _COPY_READS_AGAIN),
    (_AGENT_PLACE, 'AgentPickPlace.__init__',
     'self._step_succeeded = None',
     _SET_AT_EPISODE_START),
    (_AGENT_PLACE, 'AgentPickPlace.__init__',
     'self._step_succeeded = True',
     _SET_AT_EPISODE_START),
    (_AGENT_PLACE, 'AgentPickPlace.__init__',
     'self._current_index = None',
     _SET_AT_EPISODE_START),
    (_AGENT_PLACE, 'AgentPickPlace.__init__',
     'self._current_index = 1',
     _SET_AT_EPISODE_START),
    (_AGENT_PLACE, 'AgentPickPlace.__init__',
     "self._opening = None  # m, the fingers' measured opening after the last step",
     _SET_AT_EPISODE_START),
    (_AGENT_PLACE, 'AgentPickPlace.__init__',
     "self._opening = 1.0  # m, the fingers' measured opening after the last step",
     _SET_AT_EPISODE_START),
    (_AGENT_PLACE, 'AgentPickPlace.start_episode',
     'self._step = ""',
     _SET_AT_EPISODE_START),
    (_AGENT_PLACE, 'AgentPickPlace._current',
     'step = None',
     _READ_AGAIN),
    (_AGENT_PLACE, 'AgentPickPlace._gather',
     'observer = None',
     _READ_AGAIN + ' (a new observer lays out the same'
     ' observations)'),
    (_AGENT_PLACE, 'AgentPickPlace._gather',
     'index, facts = 1, self.facts(physics, 0, floats)',
     'a single placement\'s index is read by no one: only a sequence observes and pays by it'),
    (_AGENT_PLACE, 'AgentPickPlace._gather',
     'index, facts = 0, self.facts(physics, None, floats)',
     _READ_AGAIN),
    (_AGENT_PLACE, 'AgentPickPlace._gather',
     'index, facts = 0, self.facts(physics, 0, None)',
     _READ_AGAIN),
    (_AGENT_PLACE, 'AgentPickPlace._gather',
     'index, facts = 0, self.facts(physics, 0, )',
     _READ_AGAIN),
    (_AGENT_PLACE, 'AgentPickPlace._gather',
     'self._step = StepReading(None, facts, opening, values, floats)',
     _READ_AGAIN + ' (a reading of no time is never'
     ' current)'),
    (_AGENT_PLACE, 'AgentPickPlace.set_up',
     'self._release_above, self._closed = math.inf, +math.inf',
     _NEVER_CLOSED),
    (_AGENT_PLACE, 'AgentPlaceSequence.get_reward',
     'return rewards.paid(None, shaping, self.terminate_on_success)',
     _SHAPING_ONE_ON_SUCCESS),
    (_PROFILES, '_piecewise',
     "order = np.argsort(times, axis=None, kind=None)",
     _TIES_ALIKE),
    (_PROFILES, '_piecewise',
     "order = np.argsort(times, axis=None, )",
     _TIES_ALIKE),
    (_PROFILES, '_piecewise',
     "order = np.argsort(times, axis=None, kind='STABLE')",
     _TIES_ALIKE),
    (_PROFILES, '_piecewise',
     'bounds = np.searchsorted(ordered, (0.0,) + tuple(phase_ends), ).tolist()',
     _LEFT_DEFAULT),
    (_PROFILES, '_piecewise',
     'state[:bounds[1]] = not_started',
     _PHASES_OVERWRITE),
    (_PROFILES, '_piecewise',
     'state[bounds[+1]:] = finished',
     _PHASES_OVERWRITE),
    (_PROFILES, '_piecewise',
     'state[bounds[-2]:] = finished',
     _PHASES_OVERWRITE),
    (_PROFILES, '_shortest_trapezoid',
     'if 2.0 * d_acc < distance:',
     _TRIANGLE_BOUNDARY),
    (_PROFILES, '_triangle',
     'return 2.0 * u * u, 5.0 * u, 4.0',
     _TRIANGLE_OF_NOTHING),
    (_PROFILES, '_triangle',
     'return 2.0 * u * u, 4.0 * u, 5.0',
     _TRIANGLE_OF_NOTHING),
    (_PROFILES, 'quintic_interpolation',
     'return np.where(s <= BLEND_MIDPOINT,',
     _MIDPOINT),
    (_PROFILES, 'smoothstep',
     'if value <= BLEND_MIDPOINT:',
     _MIDPOINT),
    (_PROFILES, 'smoothstep',
     'return np.where(values <= BLEND_MIDPOINT,',
     _MIDPOINT),
    (_PROFILES, 'TrapezoidProfile.sample',
     'time = None',
     _SCALAR_PIECEWISE),
    (_PROFILES, 'TrapezoidProfile.sample',
     "time = validation.real_scalar('t', None)",
     _SCALAR_PIECEWISE),
    (_MOTION, 'Segment.__init__',
     'self.start = np.array(start, dtype=None)',
     _SEGMENT_FLOATS),
    (_MOTION, 'Segment.__init__',
     'self.start = np.array(start, )',
     _SEGMENT_FLOATS),
    (_MOTION, 'Segment.__init__',
     'self.delta = np.array(delta, dtype=None)',
     _SEGMENT_FLOATS),
    (_MOTION, 'Segment.__init__',
     'self.delta = np.array(delta, )',
     _SEGMENT_FLOATS),
    (_MOTION, 'Segment.fraction',
     'if 1 <= step <= self.n_steps:',
     _SAME_SAMPLE),
    (_MOTION, 'Segment.fraction',
     'if 0 < step <= self.n_steps:',
     _SAME_SAMPLE),
    (_MOTION, 'Segment.fraction',
     'if 0 <= step < self.n_steps:',
     _SAME_SAMPLE),
    (_MOTION, 'Segment.fraction',
     'return self.profile.sample(step / self._dt)[0]',
     _PAST_THE_END),
    (_MOTION, 'Segment.knot_after',
     'while knot < self.n_steps and fractions[knot + 1] < reach:',
     _KNOT_ON_REACH),
    (_MOTION, 'Segment.knot_after',
     'if step >= self.n_steps:',
     _LAST_STEP),
    (_MOTION, 'Segment.positions',
     'known = min(count, self.n_steps - 1)',
     _SAME_SAMPLE),
    (_MOTION, 'Segment.positions',
     'if count >= known:',
     'an empty range of steps samples nothing'),
    (_MOTION, 'Segment.positions',
     'fractions[known:] = self.profile.sample(np.arange(known, count) / self._dt)[0]',
     _PAST_THE_END),
    (_IK, '_ancestor_dofs',
     'while body > 1:',
     _PEDESTAL),
    (_IK, 'DifferentialSolver.__init__',
     'if not moving <= set(range(self._first_dof + self.n_joints)):',
     _ARM_LEADS),
    (_IK, 'DifferentialSolver.__init__',
     'self._tool_axis_given = self._tool_axis = ""  # the last tool axis given, and its unit',
     _SET_BEFORE_READ),
    (_IK, 'DifferentialSolver.__init__',
     'self._last_targets = ""  # the last step\'s targets, while its outcome is unjudged',
     _SET_BEFORE_READ),
    (_IK, 'DifferentialSolver.__init__',
     'self._last_error2 = None  # the squared error its step started from',
     _SET_BEFORE_READ),
    (_IK, 'DifferentialSolver.__init__',
     'self._last_error2 = 1.0  # the squared error its step started from',
     _SET_BEFORE_READ),
    (_IK, 'DifferentialSolver.__init__',
     'self.position_error = None  # m, the last step\'s target from the joints it started at',
     _SET_BEFORE_READ),
    (_IK, 'DifferentialSolver.__init__',
     'self.position_error = 1.0  # m, the last step\'s target from the joints it started at',
     _SET_BEFORE_READ),
    (_IK, 'DifferentialSolver.__init__',
     'self.axis_error = None  # the same for the axes, the larger of |axis x target axis|',
     _SET_BEFORE_READ),
    (_IK, 'DifferentialSolver.__init__',
     'self.axis_error = 1.0  # the same for the axes, the larger of |axis x target axis|',
     _SET_BEFORE_READ),
    (_IK, 'DifferentialSolver.__init__',
     'self.stepped = None  # whether the last `step` moved the joints',
     _SET_BEFORE_READ),
    (_IK, 'DifferentialSolver.__init__',
     'self.stepped = True  # whether the last `step` moved the joints',
     _SET_BEFORE_READ),
    (_IK, 'DifferentialSolver._adapt_damping',
     'if ratio2 >= self._grow2 and self.lambda2 < self._max_lambda2:',
     _AT_THRESHOLD),
    (_IK, 'DifferentialSolver._adapt_damping',
     'if ratio2 > self._grow2 and self.lambda2 <= self._max_lambda2:',
     _AT_THRESHOLD),
    (_IK, 'DifferentialSolver._adapt_damping',
     'elif ratio2 <= self._shrink2 and self.lambda2 > self._min_lambda2:',
     _AT_THRESHOLD),
    (_IK, 'DifferentialSolver._adapt_damping',
     'elif ratio2 < self._shrink2 and self.lambda2 >= self._min_lambda2:',
     _AT_THRESHOLD),
    (_IK, 'DifferentialSolver._make_views',
     'self._damped_flat = self._damped.reshape(-2)',
     _ANY_NEGATIVE),
    (_IK, 'DifferentialSolver._set_lambda2',
     'self._diagonal = (lambda2 * np.eye(6)).reshape(-2)',
     _ANY_NEGATIVE),
    (_IK, 'DifferentialSolver._take_step',
     'if value <= low:',
     'a joint exactly at its limit is set to it: the same'),
    (_IK, 'DifferentialSolver._take_step',
     'elif value >= high:',
     'a joint exactly at its limit is set to it: the same'),
    (_IK, 'DifferentialSolver.step',
     'if target_axis is not self._tool_axis_given or type(None) is not tuple:  # pylint: disable=unidiomatic-typecheck',
     _UNIT_RECOMPUTED),
    (_IK, 'DifferentialSolver.step',
     'if ((position_error <= self.position_tolerance and axis_error < self.axis_tolerance)',
     _TOLERANCE_EXACT),
    (_IK, 'DifferentialSolver.step',
     'if ((position_error < self.position_tolerance and axis_error <= self.axis_tolerance)',
     _TOLERANCE_EXACT),
    (_IK, 'DifferentialSolver.step',
     'or not math.isfinite(position_error - axis_error)):',
     _NOT_FINITE_EITHER),
    (_IK, 'DlsIkSolver.__init__',
     'high_inclusive=None))',
     _HIGH_EXCLUSIVE_NONE),
    (_IK, 'DlsIkSolver.__init__',
     'self._target_values = None',
     _SET_BEFORE_READ),
    (_IK, 'DlsIkSolver.__init__',
     'self._target_values = [1.0, 0.0, 0.0]',
     _SET_BEFORE_READ),
    (_IK, 'DlsIkSolver.__init__',
     'self._target_values = [0.0, 1.0, 0.0]',
     _SET_BEFORE_READ),
    (_IK, 'DlsIkSolver.__init__',
     'self._target_values = [0.0, 0.0, 1.0]',
     _SET_BEFORE_READ),
    (_IK, 'DlsIkSolver.__init__',
     'self._error_values = None',
     _SET_BEFORE_READ),
    (_IK, 'DlsIkSolver.__init__',
     'self._error_values = (1.0,) * 6',
     _SET_BEFORE_READ),
    (_IK, 'DlsIkSolver.__init__',
     'self._error_values = (0.0,) * 7',
     _SET_BEFORE_READ),
    (_IK, 'DlsIkSolver.__init__',
     'self._target_axis_values = ""  # of the last solve with a tool axis',
     _SET_BEFORE_READ),
    (_IK, 'DlsIkSolver.__init__',
     'self._finger_axis_values = ""',
     _SET_BEFORE_READ),
    (_IK, 'DlsIkSolver._add_limit_push',
     'if normalised <= LIMIT_MARGIN:',
     _PUSH_AT_MARGIN),
    (_IK, 'DlsIkSolver._add_limit_push',
     'elif normalised >= 1.0 - LIMIT_MARGIN:',
     _PUSH_AT_MARGIN),
    (_IK, 'DlsIkSolver._stalled',
     'or (axis_error >= self.axis_tolerance and axis_error < ratio * last_axis))',
     _TOLERANCE_EXACT),
    (_IK, 'DlsIkSolver._stalled',
     'return not ((position_error > self.position_tolerance',
     _TOLERANCE_EXACT),
    (_IK, 'DlsIkSolver._stalled',
     'and position_error < ratio * last_position)',
     _TOLERANCE_EXACT),
    (_IK, 'DlsIkSolver._stalled',
     'or (axis_error > self.axis_tolerance and axis_error <= ratio * last_axis))',
     _TOLERANCE_EXACT),
    (_IK, 'DlsIkSolver.forget',
     'work.factored = None',
     _FALSY_FACTORED),
    (_IK, 'DlsIkSolver.solve',
     'converged = (position_error <= self.position_tolerance',
     _TOLERANCE_EXACT),
    (_IK, 'DlsIkSolver.solve',
     'and axis_error <= self.axis_tolerance)',
     _TOLERANCE_EXACT),
    (_IK, '_ScratchArm.__init__',
     'self.lower = np.array(joint_range[:, 0], dtype=None)',
     _RANGE_FLOATS),
    (_IK, '_ScratchArm.__init__',
     'self.lower = np.array(joint_range[:, 0], )',
     _RANGE_FLOATS),
    (_IK, '_ScratchArm.__init__',
     'self.upper = np.array(joint_range[:, 1], dtype=None)',
     _RANGE_FLOATS),
    (_IK, '_ScratchArm.__init__',
     'self.upper = np.array(joint_range[:, 1], )',
     _RANGE_FLOATS),
    (_IK, '_ScratchArm._make_scratch',
     'dofs = slice(None, self._first_dof + n)',
     _ARM_LEADS),
    (_IK, '_ScratchArm._make_scratch',
     'dofs = slice(self._first_dof + n)',
     _ARM_LEADS),
    (_IK, '_ScratchArm._unit',
     'self._recent_units = [(direction, unit)] + self._recent_units[:2]',
     _THREE_UNITS),
    (_IK, '_Workspace.__init__',
     'self.factored = None',
     _FALSY_FACTORED),
    (_IK, '_tool_axis_error',
     'return 2.0 - turn if along_x >= 0.0 else turn',
     'at exactly a quarter turn the rotation\'s norm is 1: 2 - 1 and 1 are the same'),
)
