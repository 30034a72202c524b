"""Reproducing the paper (Fisac et al., ICRA 2019) and the authors' own runs.

:mod:`.paper_cases` -- ``hgtp-sumo reproduce``: the paper's case studies, outcome table and
studies (the run matrix, its report and value snapshots); :mod:`.paper` -- the paper's
expectations and the check of an outcome against them; :mod:`.authors` -- ``hgtp-sumo reproduce
--authors``: the authors' runs re-run here and compared with their logs; :mod:`.authors_data` --
the extract of the authors' runs (settings, starts, logs) and its mapping onto our settings.
Nothing is imported here: each module is imported where it is used.
"""
