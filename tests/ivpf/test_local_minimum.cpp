// Placeholder filled by the local-minimum integration test (experiment A geometry).
