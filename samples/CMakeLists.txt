# samples: added by later steps
