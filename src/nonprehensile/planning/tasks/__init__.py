"""Planning task files: single-mode (:mod:`.single_mode`) and multi-mode (:mod:`.multi_mode`)."""
