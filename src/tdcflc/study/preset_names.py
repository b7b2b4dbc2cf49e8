"""The presets' names, apart from the presets (:mod:`tdcflc.study.presets`, which imports the
simulation): what the commands' ``--help`` lists without importing MuJoCo."""

PRESET_NAMES: tuple[str, ...] = ("paper-ankle", "whole-body")
"""The presets of a trajectory's Monte Carlo (the sweep's), in the order the study runs them
(:mod:`tdcflc.study.presets` builds each)."""

LED_PRESET_NAMES: tuple[str, ...] = ("partner-tango",)
"""The led scenarios' presets (:class:`tdcflc.study.preset_types.LedPreset`: a dance led at
the hands, run by :mod:`tdcflc.tango` from the app; the sweep does not run them)."""

STUDY_PRESET_NAMES: tuple[str, ...] = PRESET_NAMES + LED_PRESET_NAMES
"""Every preset of the study's declaration: what ``tdcflc reproduce`` runs by default."""
