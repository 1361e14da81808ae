z	
rexv1