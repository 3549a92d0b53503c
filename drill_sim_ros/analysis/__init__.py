"""Reports from recorded data: one bag (:mod:`.bag_report`) and a sweep's table
(:mod:`.sweep_report`)."""
