$schema: "https://json-schema.org/draft/2020-12/schema"
title: hdmd speed-against-accuracy study (workflows/tradeoff.smk)
description: >
  Settings of the trade-off study (docs/TRADEOFF.md).  Every object rejects unknown
  keys, so a typo is reported by name.  Defaults are filled in by Snakemake's validate.
type: object
additionalProperties: false
$defs:
  count:
    description: "a positive collision count (write it as an integer: YAML reads 1e6 as a string)"
    type: integer
    minimum: 1
  knobs:
    type: object
    additionalProperties: false
    properties:
      precision: {enum: [double, float, longdouble]}
      root: {enum: [stable, textbook]}
      reset_every: {type: integer, minimum: 0}
      queue: {enum: [calendar, heap4]}
      multiplicity: {enum: [dedup, recheck]}
      scale: {type: number, exclusiveMinimum: 0}
      hosts: {enum: [dense, sparse]}
      crossing_scan: {enum: [full, forward]}
  collisions_override:
    type: object
    additionalProperties: false
    properties:
      long: {$ref: "#/$defs/count"}
      speed: {$ref: "#/$defs/count"}
      sequence: {$ref: "#/$defs/count"}
      allpairs: {$ref: "#/$defs/count"}
required: [scenes]
properties:
  name:
    type: string
    pattern: "^[A-Za-z0-9_.+ -]+$"
    default: tradeoff
  engine:
    type: object
    additionalProperties: false
    default: {}
    properties:
      make_args:
        description: extra arguments to `make -C engine all-precisions`
        type: string
        default: ""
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
        collisions: {$ref: "#/$defs/collisions_override"}
      oneOf:
        - required: [population]
        - required: [population_text]
  collisions:
    type: object
    additionalProperties: false
    default: {}
    properties:
      warmup_per_disk:
        description: collisions per disk before the long and the speed runs measure (not the sequence run)
        type: number
        minimum: 0
        default: 5
      long: {$ref: "#/$defs/count", default: 1000000}
      speed: {$ref: "#/$defs/count", default: 500000}
      sequence: {$ref: "#/$defs/count", default: 100000}
      allpairs: {$ref: "#/$defs/count", default: 15000}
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
    items: {$ref: "#/$defs/knobs"}
    default: []
  baseline:
    allOf: [{$ref: "#/$defs/knobs"}]
    default: {precision: double, root: stable, reset_every: 0}
  reference:
    allOf: [{$ref: "#/$defs/knobs"}]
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
      collisions: {$ref: "#/$defs/count", default: 2000000}
      every_per_disk: {type: number, exclusiveMinimum: 0, default: 1}
      frames_every_per_disk: {type: number, exclusiveMinimum: 0, default: 10}
      repeats: {type: integer, minimum: 1, default: 2}
