# services/survey
