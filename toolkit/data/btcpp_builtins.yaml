# The nodes BehaviorTree.CPP 4.10 registers in every factory (bt_factory.cpp),
# with the ports their providedPorts() declare. This file is the toolkit's one
# catalog of built-ins: the validator, the XSD compiler, migration and palette
# inference all read it through toolkit.builtins.
#
# Where this catalog is stricter than BT.CPP, it is so only for inputs that make
# the node throw or misbehave at its first tick (documented in the README):
#   - `required: true` on ports without a default that the node cannot run
#     without (BT.CPP has no notion of a required port and fails at tick time);
#   - child counts BT.CPP checks only at tick time (IfThenElse, WhileDoElse,
#     SwitchN) are enforced here when the tree is validated.
palette: btcpp-4.10-builtins
description: Built-in control, decorator and action nodes of BehaviorTree.CPP 4.10.
nodes:
  # ------------------------------------------------------------------ controls
  Sequence:
    kind: control
    description: Tick children in order; FAILURE at the first failure, SUCCESS when all succeed; restarts from the first child after a failure.
  AsyncSequence:
    kind: control
    description: Sequence that returns RUNNING after each child's SUCCESS, yielding to the caller between children.
  SequenceWithMemory:
    kind: control
    description: Sequence that resumes from the failed child instead of the first one on the next tick.
  Fallback:
    kind: control
    description: Tick children in order until one succeeds; FAILURE only when every child fails.
  AsyncFallback:
    kind: control
    description: Fallback that returns RUNNING after each child's FAILURE, yielding to the caller between children.
  ReactiveSequence:
    kind: control
    description: Sequence that re-ticks earlier children every tick, halting the running child when one fails.
  ReactiveFallback:
    kind: control
    description: Fallback that re-ticks earlier children every tick, halting the running child when one succeeds.
  Parallel:
    kind: control
    description: Tick all children concurrently; SUCCESS once success_count succeed, FAILURE once failure_count fail (negative counts are relative to the number of children).
    ports:
      success_count: {type: int, default: -1, description: "Children that must succeed; -1 means all."}
      failure_count: {type: int, default: 1, description: "Children that must fail to make the node fail."}
  ParallelAll:
    kind: control
    description: Tick all children until every one has finished; FAILURE if more than max_failures failed.
    ports:
      max_failures: {type: int, default: 1, description: "Failures tolerated; -1 means as many as there are children."}
  IfThenElse:
    kind: control
    description: Tick the first child as a condition; on SUCCESS tick the second, otherwise the third (or return FAILURE).
    children: {min: 2, max: 3}
  WhileDoElse:
    kind: control
    description: Like IfThenElse, but the condition is re-evaluated every tick and halts the running branch when it changes.
    children: {min: 2, max: 3}
  TryCatch:
    kind: control
    description: Tick the try children as a sequence; if one fails, tick the last child (the catch block) and return FAILURE.
    children: {min: 2}
    ports:
      catch_on_halt: {type: bool, default: false, description: "Also run the catch block when the try block is halted."}
  Switch2:
    kind: control
    description: Tick the child whose case_N equals variable, else the last (default) child; 2 cases.
    children: 3
    ports:
      variable: {description: "Value compared against each case."}
      case_1: {description: "Value selecting child 1."}
      case_2: {description: "Value selecting child 2."}
  Switch3:
    kind: control
    description: Tick the child whose case_N equals variable, else the last (default) child; 3 cases.
    children: 4
    ports:
      variable: {description: "Value compared against each case."}
      case_1: {description: "Value selecting child 1."}
      case_2: {description: "Value selecting child 2."}
      case_3: {description: "Value selecting child 3."}
  Switch4:
    kind: control
    description: Tick the child whose case_N equals variable, else the last (default) child; 4 cases.
    children: 5
    ports:
      variable: {description: "Value compared against each case."}
      case_1: {description: "Value selecting child 1."}
      case_2: {description: "Value selecting child 2."}
      case_3: {description: "Value selecting child 3."}
      case_4: {description: "Value selecting child 4."}
  Switch5:
    kind: control
    description: Tick the child whose case_N equals variable, else the last (default) child; 5 cases.
    children: 6
    ports:
      variable: {description: "Value compared against each case."}
      case_1: {description: "Value selecting child 1."}
      case_2: {description: "Value selecting child 2."}
      case_3: {description: "Value selecting child 3."}
      case_4: {description: "Value selecting child 4."}
      case_5: {description: "Value selecting child 5."}
  Switch6:
    kind: control
    description: Tick the child whose case_N equals variable, else the last (default) child; 6 cases.
    children: 7
    ports:
      variable: {description: "Value compared against each case."}
      case_1: {description: "Value selecting child 1."}
      case_2: {description: "Value selecting child 2."}
      case_3: {description: "Value selecting child 3."}
      case_4: {description: "Value selecting child 4."}
      case_5: {description: "Value selecting child 5."}
      case_6: {description: "Value selecting child 6."}
  # ---------------------------------------------------------------- decorators
  Inverter:
    kind: decorator
    description: SUCCESS becomes FAILURE and FAILURE becomes SUCCESS; RUNNING is passed through.
  ForceSuccess:
    kind: decorator
    description: Return SUCCESS whenever the child finishes, whatever it returned.
  ForceFailure:
    kind: decorator
    description: Return FAILURE whenever the child finishes, whatever it returned.
  KeepRunningUntilFailure:
    kind: decorator
    description: Return RUNNING while the child succeeds; FAILURE when it fails.
  Repeat:
    kind: decorator
    description: Tick the child again after each SUCCESS, up to num_cycles times; a failure stops the loop.
    ports:
      num_cycles: {type: int, required: true, description: "Successful repetitions; -1 repeats forever."}
  RetryUntilSuccessful:
    kind: decorator
    description: Tick the child again after each FAILURE, up to num_attempts times.
    ports:
      num_attempts: {type: int, required: true, description: "Attempts before giving up; -1 retries forever."}
  Timeout:
    kind: decorator
    description: Halt the child and return FAILURE if it is still RUNNING after msec milliseconds.
    ports:
      msec: {type: unsigned, required: true, description: "Time budget of the child in milliseconds."}
  Delay:
    kind: decorator
    description: Wait delay_msec milliseconds (returning RUNNING) before ticking the child.
    ports:
      delay_msec: {type: unsigned, required: true, description: "Delay before the first tick of the child, in milliseconds."}
  RunOnce:
    kind: decorator
    description: Tick the child until it finishes once; afterwards return SKIPPED (then_skip) or the same status.
    ports:
      then_skip: {type: bool, default: true, description: "After the first completion return SKIPPED instead of the remembered status."}
  Precondition:
    kind: decorator
    description: Tick the child only while the script `if` is true; otherwise return the status `else`.
    ports:
      if: {required: true, description: "Script condition evaluated before ticking the child."}
      else: {type: NodeStatus, default: FAILURE, description: "Status returned when the condition is false."}
  LoopInt:
    kind: decorator
    description: Pop integers from a queue into `value` and tick the child once per element.
    ports:
      queue: {direction: inout, type: any, required: true, description: "Queue of integers (a blackboard entry or a ';'-separated literal)."}
      if_empty: {type: NodeStatus, default: SUCCESS, description: "Status returned when the queue is empty."}
      value: {direction: output, type: int, description: "The element popped for this iteration."}
  LoopDouble:
    kind: decorator
    description: Pop numbers from a queue into `value` and tick the child once per element.
    ports:
      queue: {direction: inout, type: any, required: true, description: "Queue of numbers (a blackboard entry or a ';'-separated literal)."}
      if_empty: {type: NodeStatus, default: SUCCESS, description: "Status returned when the queue is empty."}
      value: {direction: output, type: double, description: "The element popped for this iteration."}
  LoopString:
    kind: decorator
    description: Pop strings from a queue into `value` and tick the child once per element.
    ports:
      queue: {direction: inout, type: any, required: true, description: "Queue of strings (a blackboard entry or a ';'-separated literal)."}
      if_empty: {type: NodeStatus, default: SUCCESS, description: "Status returned when the queue is empty."}
      value: {direction: output, type: string, description: "The element popped for this iteration."}
  LoopBool:
    kind: decorator
    description: Pop booleans from a queue into `value` and tick the child once per element.
    ports:
      queue: {direction: inout, type: any, required: true, description: "Queue of booleans (a blackboard entry or a ';'-separated literal)."}
      if_empty: {type: NodeStatus, default: SUCCESS, description: "Status returned when the queue is empty."}
      value: {direction: output, type: bool, description: "The element popped for this iteration."}
  SkipUnlessUpdated:
    kind: decorator
    description: Tick the child only if the blackboard entry changed since the last tick; otherwise return SKIPPED.
    ports:
      entry: {type: any, cpp_type: "BT::Any", required: true, description: "Blackboard entry to watch."}
  WaitValueUpdate:
    kind: decorator
    description: Return RUNNING until the blackboard entry changes, then tick the child.
    ports:
      entry: {type: any, cpp_type: "BT::Any", required: true, description: "Blackboard entry to watch."}
  # ------------------------------------------------------------------- actions
  AlwaysSuccess:
    kind: action
    description: Return SUCCESS.
  AlwaysFailure:
    kind: action
    description: Return FAILURE.
  Script:
    kind: action
    description: Run a script (assignments and expressions over the blackboard) and return SUCCESS.
    ports:
      code: {required: true, description: "The script to run."}
  ScriptCondition:
    kind: condition
    description: Evaluate a script expression; SUCCESS if it is true, FAILURE otherwise.
    ports:
      code: {type: any, required: true, description: "Expression that yields true or false."}
  SetBlackboard:
    kind: action
    description: Copy `value` into the blackboard entry named by `output_key`.
    ports:
      value: {type: any, required: true, description: "Value (or blackboard pointer) to write."}
      output_key: {direction: inout, type: any, required: true, description: "Name of the blackboard entry to write."}
  UnsetBlackboard:
    kind: action
    description: Remove an entry from the blackboard.
    ports:
      key: {required: true, description: "Key of the entry to remove."}
  Sleep:
    kind: action
    description: Return RUNNING for msec milliseconds, then SUCCESS.
    ports:
      msec: {type: unsigned, required: true, description: "Time to sleep in milliseconds."}
  WasEntryUpdated:
    kind: action
    description: SUCCESS if the blackboard entry changed since the last tick, FAILURE otherwise.
    ports:
      entry: {type: any, cpp_type: "BT::Any", required: true, description: "Blackboard entry to check."}
