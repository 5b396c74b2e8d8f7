# jinja2 templates that turn the phrases of a node's children into the phrase of
# the node (toolkit/synth/describe.py). Each key lists variants; the describer
# picks one with the sample's seeded generator. Variables: `a`, `b`, `c` (the
# children's phrases), `kids` (all of them), `cond` / `neg` (a condition said
# positively / negatively), `n` (a count as said: "3" or "three"), `secs`, `hz`,
# `items`, `name`. Explicit variants say what happens on failure in so many
# words; implicit ones only imply it ("with ... as a backup").
sequence:
  - "{{ kids[:-1]|join(', ') }} and then {{ kids[-1] }}"
  - "{{ kids[:-1]|join(', then ') }}, then {{ kids[-1] }}"
  - "{{ kids[:-1]|join(', ') }}, after which {{ kids[-1] }}"
check:
  - "make sure {{ cond }}"
  - "check that {{ cond }}, and stop if not"
  - "continue only if {{ cond }}"
guard:            # Fallback[condition, action...]: act only when the condition fails
  - "if {{ neg }}, {{ rest }}"
  - "unless {{ cond }}, {{ rest }}"
  - "{{ rest }} if {{ neg }}"
  - "check whether {{ cond }} and, if not, {{ rest }}"
guard_inverted:   # the same with an inverted condition: say it positively
  - "if {{ neg }}, {{ rest }}"
  - "{{ rest }} if {{ neg }}"
  - "when {{ neg }}, {{ rest }}"
gated:            # Sequence[condition, action]: act only when the condition holds
  - "if {{ cond }}, {{ rest }}"
  - "{{ rest }}, but only if {{ cond }}"
  - "{{ rest }} provided that {{ cond }}"
fallback:
  - "{{ a }}; if that fails, {{ others|join('; if that fails too, ') }}"
  - "try to {{ a }}, and if that does not work, {{ others|join(', or failing that, ') }}"
  - "{{ a }} (or, if that is not possible, {{ others|join(', or else ') }})"
  - "{{ a }}, falling back to {{ others|join(', then to ') }} if it fails"
  - "{{ a }}; as a backup plan, {{ others|join(', or else ') }}"
retry:
  - "{{ a }}, retrying up to {{ n }} times in all"
  - "make up to {{ n }} attempts to {{ a }}"
  - "{{ a }}; if it fails, try again, {{ n }} attempts at most"
  - "try up to {{ n }} times to {{ a }}"
retry_forever:
  - "keep trying to {{ a }} until it works"
  - "{{ a }}, retrying as often as it takes"
repeat:
  - "{{ a }}, {{ n }} times in a row"
  - "repeat this {{ n }} times: {{ a }}"
  - "do the following {{ n }} times: {{ a }}"
repeat_forever:
  - "{{ a }}, over and over without stopping"
  - "repeat this forever: {{ a }}"
recovery:          # `one`: the count is 1
  - "{{ a }}; if that fails, recover by trying to {{ b }} and then try again (at most {{ n }} recover{{ 'y' if one else 'ies' }})"
  - "try to {{ a }}, and whenever it fails, {{ b }} before retrying, up to {{ n }} recovery round{{ '' if one else 's' }}"
  - "{{ a }}, and on failure run a recovery ({{ b }}) and retry, {{ n }} recover{{ 'y' if one else 'ies' }} at most"
round_robin:
  - "one of the following in turn: {{ kids|join(', or ') }}"
  - "take turns between {{ kids|join(', ') }} (one per round)"
reactive_guard:    # ReactiveSequence[condition, action]
  - "{{ rest }}, but keep checking that {{ cond }} and stop as soon as it no longer holds"
  - "{{ rest }} while {{ cond }}, aborting the moment that changes"
  - "{{ rest }}, watching continuously that {{ cond }} and stopping at once otherwise"
reactive_sequence:
  - "{{ kids[:-1]|join(', ') }} and {{ kids[-1] }}, re-checking the earlier steps all the time"
reactive_until:    # ReactiveFallback[condition, action]
  - "{{ rest }} until {{ cond }}"
  - "keep trying to {{ rest }}, stopping as soon as {{ cond }}"
  - "{{ rest }}, checking all the time whether {{ cond }} already and stopping once it does"
reactive_fallback:
  - "prefer to {{ a }}, re-checking it all the time, and otherwise {{ others|join(', or ') }}"
monitor:           # Parallel[action, KeepRunningUntilFailure[condition]]
  - "{{ a }}, while watching that {{ cond }}, and abort if that stops being true"
  - "{{ a }} and meanwhile monitor that {{ cond }}; stop the moment it does not hold"
  - "{{ a }}, keeping an eye on whether {{ cond }} at the same time and giving up otherwise"
parallel:
  - "at the same time, {{ kids|join(' and ') }}{{ until }}"
  - "{{ kids|join(' while you also ') }} in parallel{{ until }}"
timeout:
  - "{{ a }}, giving up after {{ secs }} seconds"
  - "{{ a }} within {{ secs }} seconds or abandon it"
  - "allow at most {{ secs }} seconds to {{ a }}"
force_success:
  - "try to {{ a }}, but carry on even if it fails"
  - "{{ a }} if possible; a failure there does not matter"
  - "{{ a }}, continuing regardless of whether it works"
force_failure:
  - "{{ a }}, and then report failure anyway"
if_else:
  - "if {{ cond }}, {{ b }}; otherwise {{ c }}"
  - "{{ b }} if {{ cond }}, else {{ c }}"
  - "depending on whether {{ cond }}: if so, {{ b }}, otherwise {{ c }}"
if_only:
  - "if {{ cond }}, {{ b }}"
keep_running:
  - "keep going ({{ a }}) until it fails"
loop:
  - "for each of {{ items }} in turn, {{ a }}"
  - "go through {{ items }} one by one and {{ a }}"
  - "loop over {{ items }}: for each one, {{ a }}"
rate:
  - "{{ a }}, at most {{ hz }} times per second"
  - "{{ a }} at a rate of {{ hz }} Hz"
distance:
  - "{{ a }} each time the robot has travelled {{ d }} m"
pipeline:
  - "{{ kids[:-1]|join(', ') }} and {{ kids[-1] }} as a pipeline, so that the earlier steps keep running while the last one is still going"
single:
  - "{{ a }}, but only once"
subtree_first:
  - "{{ a }} (as a reusable routine, \"{{ name }}\")"
  - "run a routine called \"{{ name }}\" that does this: {{ a }}"
subtree_again:
  - "run the \"{{ name }}\" routine again: {{ a }}"
  - "use the same \"{{ name }}\" routine to {{ a }}"
sleep:
  - "pause for {{ secs }} seconds"
delay:
  - "wait {{ secs }} seconds, then {{ a }}"
invert:
  - "{{ a }}, treating success as failure and failure as success"
always_success:
  - "do nothing and succeed"
always_failure:
  - "report failure"
set_blackboard:
  - "set the entry {{ key }} to {{ value }}"
script:
  - "run the script \"{{ code }}\""
# Whole descriptions: `steps` are the main tree's top-level phrases; `goal` is
# a goal statement when one can be said, used by the goal-first layouts.
layout:            # any steps
  - "{% for s in steps %}{% if loop.first and loop.length > 1 %}First, {{ s }}.{% elif loop.first %}{{ s|cap }}.{% elif loop.last %} Finally, {{ s }}.{% else %} Then {{ s }}.{% endif %}{% endfor %}"
  - "{% for s in steps %}{% if loop.first %}{{ s|cap }}.{% else %} After that, {{ s }}.{% endif %}{% endfor %}"
  - "{% if steps|length > 1 %}Steps: {% for s in steps %}({{ loop.index }}) {{ s }}{% if not loop.last %}; {% endif %}{% endfor %}.{% else %}{{ steps[0]|cap }}.{% endif %}"
  - "{% for s in steps %}{% if loop.first %}{{ s|cap }}.{% elif loop.last %} Last, {{ s }}.{% else %} Next, {{ s }}.{% endif %}{% endfor %}"
layout_simple:     # steps without commas of their own
  - "{{ steps|join(', then ')|cap }}."
  - "{% if steps|length > 1 %}{{ steps[:-1]|join(', ')|cap }} and then {{ steps[-1] }}.{% else %}{{ steps[0]|cap }}.{% endif %}"
  - "I need the robot to {{ steps[:-1]|join(', to ') }}{% if steps|length > 1 %} and then to {% endif %}{{ steps[-1] }}."
layout_request:    # steps that each start with a verb
  - "The robot should {{ steps[:-1]|join('. Then it should ') }}{% if steps|length > 1 %}. Then it should {% endif %}{{ steps[-1] }}."
  - "Please {{ steps[:-1]|join('. Next, ') }}{% if steps|length > 1 %}. Finally, {% endif %}{{ steps[-1] }}."
  - "Your job: {{ steps|join('; then ') }}."
goal_layout:
  - "Goal: {{ goal }}. {{ body }}"
  - "The aim is {{ goal }}. To get there, {{ body_lower }}"
  - "{{ goal|cap }} is what we want in the end. {{ body }}"
goals:
  at: ["the robot ending up at {{ place }}", "to finish at {{ place }}"]
  in: ["{{ object }} ending up {{ into }} {{ target }}", "to have {{ object }} {{ into }} {{ target }}"]
  stack: ["{{ object }} sitting on {{ on }}", "to have {{ object }} stacked on {{ on }}"]
  charged: ["a charged battery", "to finish with the battery charged"]
