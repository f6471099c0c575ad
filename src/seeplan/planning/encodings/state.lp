% state.lp -- state constraints, one copy per time point.
%
% Input : below/3 (base.lp at time 0, actions.lp later), object/1
% Output: integrity constraints only

#program state(t).

% caused false if is_below(obj,obj)
:- below(O,O,t), object(O).
% (caused false if is_at(obj)=loc & is_at(obj')=loc, obj /= obj', holds at
% time 0 by the instance's validation and later by the precondition that
% loc is free: it needs no rule of its own.)
