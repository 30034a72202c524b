"""The user's own SUMO: drive one vehicle of a simulation the user runs or configured.

:mod:`.controller` -- :class:`~hgtp_sumo.takeover.controller.Controller`, the planner inside the
user's own libsumo/TraCI loop (also ``hgtp_sumo.Controller``); :mod:`.attach` -- ``hgtp-sumo
attach``: a ``.sumocfg`` run with one of its vehicles driven by a planner, written as a run
folder; :mod:`.export` -- a scenario written out as a plain SUMO configuration. Nothing is
imported here: each module is imported where it is used.
"""
