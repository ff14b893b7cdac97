# services/field_sim
