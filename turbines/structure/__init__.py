"""The Exudyn structure layer: flexible bodies (:mod:`.bodies`), the assembled HAWT
(:mod:`.hawt`) and VAWT (:mod:`.vawt`) models, modal analysis (:mod:`.modal`), and the pure-numpy
beam FE (:mod:`.beamfe`), Craig-Bampton reduction (:mod:`.reduction`) and mass properties
(:mod:`.mass`) they are built from. Nothing is imported here, so the pure modules load without
Exudyn."""
