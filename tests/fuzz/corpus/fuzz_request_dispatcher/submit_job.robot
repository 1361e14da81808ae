Â
rexwallô:vor