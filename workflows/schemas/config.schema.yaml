$schema: "https://json-schema.org/draft/2020-12/schema"
title: hdmd workflow configuration
description: >
  Settings of the Table 1 reproduction (section `table1`), of the N-scaling study
  (section `scaling`) and of the speed-against-accuracy study (section `tradeoff`).  Every object rejects unknown keys, so a typo is reported by
  name instead of being silently ignored.  Defaults below are filled in by Snakemake's
  `validate`.
type: object
additionalProperties: false
$defs:
  population_name:
    type: string
    enum: [mono, mono+1x50, mono+30lin, mono+200lin, lognormal]
  variant:
    type: string
    enum: [standard, generalized-dedup, generalized-recheck, generalized-auto, hgrid]
  count:
    description: "a positive collision count (write it as an integer: YAML reads 1e6 as a string)"
    type: number
    minimum: 1
  seed:
    type: integer
    minimum: 0
  collisions_by_method:
    type: object
    additionalProperties: false
    properties:
      generalized: {$ref: "#/$defs/count"}
      standard: {$ref: "#/$defs/count"}
      hgrid: {$ref: "#/$defs/count"}
  # the trade-off study's
  to_count:
    description: "a positive collision count (write it as an integer: YAML reads 1e6 as a string)"
    type: integer
    minimum: 1
  to_knobs:
    type: object
    additionalProperties: false
    properties:
      precision: {enum: [double, float, longdouble]}
      root: {enum: [stable, textbook]}
      reset_every: {type: integer, minimum: 0}
      queue: {enum: [calendar, heap4]}
      multiplicity: {enum: [dedup, recheck]}
      scale: {type: number, exclusiveMinimum: 0}
      hosts: {enum: [symmetric, dense, sparse]}
      crossing_scan: {enum: [auto, full, forward]}
  to_collisions_override:
    type: object
    additionalProperties: false
    properties:
      long: {$ref: "#/$defs/to_count"}
      speed: {$ref: "#/$defs/to_count"}
      sequence: {$ref: "#/$defs/to_count_or_skip"}
      allpairs: {$ref: "#/$defs/to_count_or_skip"}
  to_count_or_skip:
    description: >
      a collision count, or 0: not run (the report says so; a scene too large for the
      O(N^2) all-pairs check, or for the sequence comparison)
    type: integer
    minimum: 0
properties:
  name:
    description: label of this configuration, printed in the report
    type: string
    pattern: "^[A-Za-z0-9_.+ -]+$"
    default: unnamed
  smoke:
    description: >
      a smoke test (the quick configs): reduced work that checks the pipeline end to end;
      the report opens with a banner saying that its numbers are not measurements
    type: boolean
    default: false
  engine:
    type: object
    additionalProperties: false
    default: {}
    properties:
      binary:
        description: >
          use this prebuilt engine instead of building engine/ (path; relative paths
          are taken from the repository root).  null: build with `make -C engine`.
        type: [string, "null"]
        default: null
      make_args:
        description: extra arguments to `make -C engine`, e.g. "OPTFLAGS=-O3"
        type: string
        default: ""
  paper:
    type: object
    additionalProperties: false
    default: {}
    properties:
      table:
        description: the paper's Table 1 (CSV), relative to the repository root
        type: string
        default: report/paper/table1.csv
      replication:
        description: the replication brief whose decisions the report quotes
        type: string
        default: report/paper/REPLICATION.md
  warmup_factor:
    description: >
      warm-up collisions before measuring = floor(warmup_factor * N) + 1
      (the paper: until the collisions exceed the number of disks)
    type: number
    minimum: 0
    default: 1
  progress_seconds:
    description: engine progress line every so many wall seconds (0 = off)
    type: number
    minimum: 0
    default: 0
  figures:
    type: object
    additionalProperties: false
    default: {}
    properties:
      fig2_diameter:
        description: diameter of the disk of the paper's Fig. 2
        type: number
        exclusiveMinimum: 0
        default: 22
      fig2_r0:
        description: smallest radius in the system for Fig. 2 (Eq. 1's R0)
        type: number
        exclusiveMinimum: 0
        default: 0.495
      initial_state_max_n:
        description: draw initial-state pictures of populations up to this many disks
        type: integer
        minimum: 0
        default: 20000
  table1:
    description: the Table 1 reproduction; leave out to skip it
    type: object
    additionalProperties: false
    required: [populations]
    properties:
      populations:
        description: Table 1 rows to run (names of `hdmd generate --population`)
        type: array
        minItems: 1
        uniqueItems: true
        items: {$ref: "#/$defs/population_name"}
      multiplicity:
        description: multiplicity policies of the generalized method to measure (paper sec. 4)
        type: array
        minItems: 1
        uniqueItems: true
        items: {type: string, enum: [dedup, recheck]}
        default: [dedup, recheck]
      primary_multiplicity:
        description: the policy whose numbers stand in the Table 1 comparison
        type: string
        enum: [dedup, recheck]
        default: dedup
      unswept_variants:
        description: >
          variants measured without a sweep (issue 12), beside the swept standard and
          generalized-<multiplicity>: generalized-auto (the engine's cost model picks the
          scale, `hdmd run --scale auto`, multiplicity dedup) and hgrid (the hierarchical
          grid, `hdmd run --method hgrid`: needs an engine that has it).  Each is run
          sweep.repeats times on the sweep's state (to size its repeats) and then at
          every repeat seed.
        type: array
        uniqueItems: true
        items: {type: string, enum: [generalized-auto, hgrid]}
        default: [generalized-auto]
      scenes:
        description: >
          scenes beyond Table 1 (issue 12), each a population file's text; they run
          through the same sweep, optimum and repeats as the Table 1 rows, as the
          population scene-<name>, with the settings of `scene_settings`
        type: object
        default: {}
        propertyNames: {pattern: "^[a-z0-9][a-z0-9_.+-]*$"}
        additionalProperties:
          type: object
          additionalProperties: false
          required: [population_text]
          properties:
            population_text:
              description: a population file (docs/POPULATIONS.md), checked by `hdmd generate`
              type: string
              minLength: 1
            description:
              description: one line for the report
              type: string
              default: ""
            collisions:
              description: this scene's measured collisions per sweep run, by method
              $ref: "#/$defs/collisions_by_method"
      scene_settings:
        description: the sweep and repeats of the scenes (the Table 1 rows keep sweep and repeats)
        type: object
        additionalProperties: false
        default: {}
        properties:
          scales:
            description: scaling factors s of the generalized method swept on the scenes
            type: array
            minItems: 1
            uniqueItems: true
            items: {type: number, exclusiveMinimum: 0}
            default: [0.3, 0.5, 0.75, 1, 1.5]
          cell_factors:
            description: cell factors of the standard method swept on the scenes
            type: array
            minItems: 1
            uniqueItems: true
            items: {type: number, minimum: 1}
            default: [1, 1.5, 2]
          sweep_repeats:
            description: runs per sweep point on the scenes
            type: integer
            minimum: 1
            default: 1
          seeds:
            description: repeat seeds of every scene (five independent states)
            type: array
            minItems: 1
            uniqueItems: true
            items: {$ref: "#/$defs/seed"}
            default: [201, 202, 203, 204, 205]
          target_seconds:
            description: measured collisions per scene repeat = the sweep's median rate at the optimum times this
            type: number
            exclusiveMinimum: 0
            default: 6
      sweep:
        type: object
        additionalProperties: false
        default: {}
        properties:
          seed:
            description: seed of the state every sweep run starts from
            $ref: "#/$defs/seed"
            default: 1
          repeats:
            description: runs per sweep point; the optimum is the best median
            type: integer
            minimum: 1
            default: 3
          scales:
            description: scaling factors s of the generalized method
            type: array
            minItems: 1
            uniqueItems: true
            items: {type: number, exclusiveMinimum: 0}
            default: [0.5, 0.75, 1, 1.25, 1.5, 2, 2.5, 3]
          cell_factors:
            description: standard method's cell side as a multiple (>= 1) of the largest diameter
            type: array
            minItems: 1
            uniqueItems: true
            items: {type: number, minimum: 1}
            default: [1, 1.25, 1.5, 2, 3]
          collisions:
            description: measured collisions per sweep run, by method
            $ref: "#/$defs/collisions_by_method"
            default: {generalized: 2000000, standard: 200000}
          collisions_by_population:
            description: per-population overrides of `collisions`
            type: object
            propertyNames: {$ref: "#/$defs/population_name"}
            additionalProperties: {$ref: "#/$defs/collisions_by_method"}
            default: {}
          max_wall_seconds:
            description: cut a sweep run's measurement after so many wall seconds (0 = never)
            type: number
            minimum: 0
            default: 5
      repeats:
        type: object
        additionalProperties: false
        default: {}
        properties:
          seeds:
            description: one repeat per seed at each population's optimum (distinct seeds)
            type: array
            minItems: 1
            uniqueItems: true
            items: {$ref: "#/$defs/seed"}
            default: [101, 102, 103, 104, 105]
          target_seconds:
            description: >
              measured collisions per repeat = the sweep's median rate at the optimum
              times this many seconds (rounded to 2 significant digits)
            type: number
            exclusiveMinimum: 0
            default: 10
          min_collisions: {$ref: "#/$defs/count", default: 100000}
          max_collisions: {$ref: "#/$defs/count", default: 200000000}
          max_wall_seconds:
            description: safety limit on a repeat's measurement (0 = none); a cut run is flagged
            type: number
            minimum: 0
            default: 0
  scaling:
    description: rate and memory against N at fixed densities; leave out to skip it
    type: object
    additionalProperties: false
    required: [families, n]
    properties:
      families:
        description: >
          populations grown to N disks at the area fraction of a Table 1 row: the box side
          is 220 * sqrt(N / N_row), the size distribution that of the row
        type: array
        minItems: 1
        items:
          type: object
          additionalProperties: false
          required: [name, like]
          properties:
            name: {type: string, pattern: "^[A-Za-z0-9_]+$"}
            like:
              description: the Table 1 row whose size distribution and density are kept
              type: string
              enum: [mono, lognormal]
            scale:
              description: generalized method's scaling factor
              type: number
              exclusiveMinimum: 0
              default: 1
            cell_factor:
              description: standard method's cell factor
              type: number
              minimum: 1
              default: 1
      n:
        description: numbers of disks
        type: array
        minItems: 1
        uniqueItems: true
        items: {type: integer, minimum: 100}
      variants:
        description: methods to run, each up to its largest N
        type: object
        propertyNames: {$ref: "#/$defs/variant"}
        additionalProperties:
          type: object
          additionalProperties: false
          properties:
            max_n: {type: integer, minimum: 100, default: 100000000}
        default: {generalized-dedup: {}, standard: {}}
      seeds:
        type: array
        minItems: 1
        uniqueItems: true
        items: {$ref: "#/$defs/seed"}
        default: [201, 202, 203]
      collisions:
        description: measured collisions per run = max(min, per_disk * N)
        type: object
        additionalProperties: false
        default: {}
        properties:
          per_disk: {type: number, exclusiveMinimum: 0, default: 2}
          min: {$ref: "#/$defs/count", default: 2000000}
      max_wall_seconds:
        description: safety limit on a run's measurement (0 = none); a cut run is flagged
        type: number
        minimum: 0
        default: 120
      checkpoint_every:
        description: >
          collisions between a run's checkpoints (0 = only when the job is signalled);
          a rerun after a kill resumes from the last one (README, "Checkpoints")
        type: integer
        minimum: 0
        default: 20000000
  soak:
    description: >
      a long checkpointed run per Table 1 row with the physics checks at every
      checkpoint (docs/SOAK.md); a target of its own (snakemake soak), not part of `all`
    type: object
    additionalProperties: false
    properties:
      populations:
        type: array
        minItems: 1
        uniqueItems: true
        items: {$ref: "#/$defs/population_name"}
        default: [mono, mono+1x50, mono+30lin, mono+200lin, lognormal]
      seed: {$ref: "#/$defs/seed", default: 1}
      method: {type: string, enum: [generalized, standard], default: generalized}
      scale:
        description: "generalized method scaling factor (standard: the cell factor)"
        type: number
        exclusiveMinimum: 0
        default: 1
      collisions:
        description: collisions over all the populations, shared equally
        type: integer
        minimum: 1
        default: 1000000000
      checkpoint_every:
        description: collisions between checkpoints (and checks) of each run
        type: integer
        minimum: 1
        default: 10000000
      max_overlap:
        description: deepest overlap allowed at a checkpoint (state units)
        type: number
        minimum: 0
        default: 1.0e-9
      max_drift:
        description: largest relative kinetic-energy drift allowed at a checkpoint
        type: number
        minimum: 0
        default: 1.0e-8
  dynamic:
    description: >
      "Table 2" (issue 13 part 4, workflows/dynamic.smk): the collision rate during growth
      and during coagulation from monodisperse disks, every variant, every seed,
      checkpointed; `snakemake dynamic` or `make dynamic` (also part of `all`)
    type: object
    additionalProperties: false
    properties:
      population:
        description: the start state's population (Table 1 row 1, mono, is N = 10^4 monodisperse)
        $ref: "#/$defs/population_name"
        default: mono
      seeds:
        description: one start state and run per seed and variant (the repeats)
        type: array
        minItems: 1
        uniqueItems: true
        items: {$ref: "#/$defs/seed"}
        default: [1, 2, 3, 4, 5]
      variants:
        description: >
          the methods compared; hgrid (issue 12's fourth method) where the engine and
          run_engine.py have it
        type: array
        minItems: 1
        uniqueItems: true
        items: {type: string, enum: [standard, generalized-dedup, generalized-recheck, hgrid]}
        default: [generalized-dedup, standard]
      scale: {description: the generalized method's scaling factor, type: number, exclusiveMinimum: 0, default: 1}
      cell_factor: {description: the standard method's cell factor, type: number, minimum: 1, default: 1}
      growth:
        type: object
        additionalProperties: false
        default: {}
        properties:
          mode:
            description: >
              dynamic: the runs grow (--grow) (the engine flags); static: the same runs without
              them, equilibrium runs of the same length (a stand-in for an engine without
              them, and the baseline the dynamic rates compare with)
            type: string
            enum: [dynamic, static]
            default: dynamic
          checkpoint_every:
            description: >
              collisions between checkpoints of each run; with any value > 0 a run killed
              by SIGTERM checkpoints too and resumes; 0: no checkpoints (for an engine that
              refuses them beside the process's flags)
            type: integer
            minimum: 0
            default: 5000000
          enabled: {type: boolean, default: true}
          rate:
            description: "G of --grow G: r(t) = r(0) (1 + G t)"
            type: number
            exclusiveMinimum: 0
            default: 0.001
          until_pressure:
            description: "--until-pressure P, the reduced pressure that ends a run (null: none)"
            type: [number, "null"]
            exclusiveMinimum: 0
            default: 100
          collisions: {description: the most collisions of a run, $ref: "#/$defs/count", default: 20000000}
          observe_every:
            description: collisions between rows of each run's series (--observe series)
            $ref: "#/$defs/count"
            default: 50000
      coagulation:
        type: object
        additionalProperties: false
        default: {}
        properties:
          mode:
            description: >
              dynamic: the runs coagulate (--coagulate) (the engine flags); static: the same runs without
              them, equilibrium runs of the same length (a stand-in for an engine without
              them, and the baseline the dynamic rates compare with)
            type: string
            enum: [dynamic, static]
            default: dynamic
          checkpoint_every:
            description: >
              collisions between checkpoints of each run; with any value > 0 a run killed
              by SIGTERM checkpoints too and resumes; 0: no checkpoints (for an engine that
              refuses them beside the process's flags)
            type: integer
            minimum: 0
            default: 5000000
          enabled: {type: boolean, default: true}
          thermostat:
            description: --thermostat (merged disks at the initial temperature)
            type: boolean
            default: true
          until_disks:
            description: --until-disks M, the disks left that end a run
            type: integer
            minimum: 1
            default: 1000
          collisions: {description: the most collisions of a run, $ref: "#/$defs/count", default: 20000000}
          observe_every:
            description: >
              collisions between rows of each run's series (a merge is not a collision: a run
              from 10^4 to 10^3 disks has about 9000 collisions)
            $ref: "#/$defs/count"
            default: 100
      validation:
        description: >
          the physics checks of issue 13 part 3 as runs of the workflow, in Table 2's report
          section (workflows/dynamic.smk; generalized method, dedup, scale 1): jamming of the
          bidisperse 1:1.4 mixture against O'Hern et al.'s phi_J, psi_6 after slow and fast
          growth of monodisperse disks, thermostatted coagulation against mean-field Smoluchowski
        type: object
        additionalProperties: false
        default: {}
        properties:
          enabled: {type: boolean, default: true}
          jamming:
            type: object
            additionalProperties: false
            default: {}
            properties:
              n:
                description: disk counts (one run per count and seed)
                type: array
                minItems: 1
                uniqueItems: true
                items: {type: integer, minimum: 2}
                default: [1000]
              seeds: {type: array, minItems: 1, uniqueItems: true, items: {$ref: "#/$defs/seed"}, default: [1, 2, 3]}
              phi: {description: area fraction of the inserted start state, type: number, exclusiveMinimum: 0, maximum: 0.55, default: 0.5}
              rate: {description: "G of --grow G", type: number, exclusiveMinimum: 0, default: 0.01}
              until_pressure: {description: the reduced pressure that ends a run, type: number, exclusiveMinimum: 0, default: 1000}
              phi_j: {description: "the reference, O'Hern et al. PRE 68 (2003)", type: number, default: 0.842}
              tolerance: {description: "|phi - phi_J| accepted (tests/test_growth.py's reasons)", type: number, exclusiveMinimum: 0, default: 0.015}
          crystal:
            type: object
            additionalProperties: false
            default: {}
            properties:
              n: {type: integer, minimum: 7, default: 400}
              seed: {$ref: "#/$defs/seed", default: 7}
              phi: {type: number, exclusiveMinimum: 0, maximum: 0.55, default: 0.5}
              slow_rate: {description: "G of the slow growth (crystallises)", type: number, exclusiveMinimum: 0, default: 0.003}
              fast_rate: {description: "G of the fast growth (the contrast)", type: number, exclusiveMinimum: 0, default: 0.1}
              until_pressure: {type: number, exclusiveMinimum: 0, default: 300}
          coagulation:
            type: object
            additionalProperties: false
            default: {}
            properties:
              n0: {description: monomers at the start, type: integer, minimum: 10, default: 20000}
              seed: {$ref: "#/$defs/seed", default: 1}
              phi: {description: area fraction (dilute), type: number, exclusiveMinimum: 0, maximum: 0.3, default: 0.02}
              until_disks: {type: integer, minimum: 1, default: 2000}
              points: {description: frames of the run (the mean field is compared at each), type: integer, minimum: 2, default: 10}
  tradeoff:
    description: >
      the speed-against-accuracy study (docs/TRADEOFF.md, `make tradeoff`): every setting
      (a combination of engine knobs) on every scene from one shared start state
    type: object
    additionalProperties: false
    required: [scenes]
    properties:
      warmup_factor:
        description: >
          warm-up collisions before the long and the speed runs measure (not the sequence
          run) = floor(warmup_factor * N) + 1, the formula of the top-level warmup_factor
        type: number
        minimum: 0
        default: 5
      scenes:
        description: name -> a Table 1 built-in (population) or population-file text (population_text)
        type: object
        minProperties: 1
        propertyNames: {pattern: "^[A-Za-z0-9_+-]+$"}
        additionalProperties:
          type: object
          additionalProperties: false
          required: [seed]
          properties:
            population: {enum: [mono, mono+1x50, mono+30lin, mono+200lin, lognormal]}
            population_text: {type: string}
            seed: {type: integer, minimum: 0}
            collisions: {$ref: "#/$defs/to_collisions_override"}
            # per-scene overrides (issue 9): a large scene runs a few settings, cheaply
            warmup_factor: {type: number, minimum: 0, description: "this scene's warm-up (else the study's)"}
            speed:
              type: object
              additionalProperties: false
              properties:
                repeats: {type: integer, minimum: 1}
            grid:
              description: >
                this scene's accuracy grid instead of the study's; a knob it leaves out
                takes the baseline's value (the baseline and the reference always run)
              type: object
              additionalProperties: false
              properties:
                precision: {type: array, minItems: 1, items: {enum: [double, float, longdouble]}}
                root: {type: array, minItems: 1, items: {enum: [stable, textbook]}}
                reset_every: {type: array, minItems: 1, items: {type: integer, minimum: 0}}
            variations:
              description: this scene's variations instead of the study's ([] = none)
              type: array
              items: {$ref: "#/$defs/to_knobs"}
          oneOf:
            - required: [population]
            - required: [population_text]
      collisions:
        type: object
        additionalProperties: false
        default: {}
        properties:
          long: {$ref: "#/$defs/to_count", default: 1000000}
          speed: {$ref: "#/$defs/to_count", default: 500000}
          sequence: {$ref: "#/$defs/to_count", default: 100000}
          allpairs: {$ref: "#/$defs/to_count", default: 15000}
          overlap_samples: {type: integer, minimum: 1, default: 20}
      speed:
        type: object
        additionalProperties: false
        default: {}
        properties:
          repeats: {type: integer, minimum: 1, default: 3}
      grid:
        description: the accuracy knobs; every combination is a setting
        type: object
        additionalProperties: false
        default: {}
        properties:
          precision: {type: array, minItems: 1, items: {enum: [double, float, longdouble]}, default: [double, float, longdouble]}
          root: {type: array, minItems: 1, items: {enum: [stable, textbook]}, default: [stable, textbook]}
          reset_every: {type: array, minItems: 1, items: {type: integer, minimum: 0}, default: [0]}
      variations:
        description: one setting each, the baseline with these knobs changed
        type: array
        items: {$ref: "#/$defs/to_knobs"}
        default: []
      baseline:
        allOf: [{$ref: "#/$defs/to_knobs"}]
        default: {precision: double, root: stable, reset_every: 0}
      reference:
        allOf: [{$ref: "#/$defs/to_knobs"}]
        default: {precision: longdouble, root: stable, reset_every: 0}
      compare:
        type: object
        additionalProperties: false
        default: {}
        properties:
          match_tol_tau: {type: number, exclusiveMinimum: 0, default: 1.0e-3}
          divergence_window: {type: integer, minimum: 1, default: 100}
      observe_cost:
        type: object
        additionalProperties: false
        default: {}
        properties:
          scene: {type: [string, "null"], default: null}
          collisions: {$ref: "#/$defs/to_count", default: 2000000}
          every_per_disk: {type: number, exclusiveMinimum: 0, default: 1}
          frames_every_per_disk: {type: number, exclusiveMinimum: 0, default: 10}
          repeats: {type: integer, minimum: 1, default: 2}
anyOf:
  - required: [table1]
  - required: [scaling]
  - required: [tradeoff]
  - required: [soak]
  - required: [dynamic]
