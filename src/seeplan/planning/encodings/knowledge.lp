% knowledge.lp -- INT only: what is known of the checks so far, and what a
% candidate plan would still have to ask.  Search control, not C+ laws: no
% rule here changes which plans are feasible (checks.lp decides that through
% unstackable/4 and blocks/2).
%
% Input : stack_check/5, reach_check/6 (checks.lp)
%         externals open_unstackable/4, open_blocks/2: the basis is undecided
%                   (neither known to fail nor known to pass);
%                   unknown/1: the object's shape has not been asked yet;
%                   asks(O,R,L,Rp,X): X is in the fewest unknown objects of an
%                   open stack check whose answers may prove it (the lower
%                   alone, when some answer for it decides the check);
%                   decided_only: only plans whose checks are all decided.
% Output: open_check/1, needs_query/2, and a #minimize over needs_query:
%         the fewest objects whose shapes a candidate still needs.

#program base.
#external open_unstackable(O,R,P,Rp) : object(O), object(P), O != P, orient(R), orient(Rp).
#external open_blocks(B,R) : object(B), orient(R).
#external unknown(O) : object(O).
#external asks(O,R,L,Rp,X) : object(O), object(L), O != L, orient(R), orient(Rp), X = (O;L).
#external decided_only.

#program step(t).

% a check of step t whose basis is undecided
open_check(t) :- stack_check(O,R,L,Rp,t), open_unstackable(O,R,L,Rp).
open_check(t) :- reach_check(B,_,Rb,_,_,t), open_blocks(B,Rb).

% phase 1: plans that need no new query
:- decided_only, open_check(t).

% phase 2: a plan that needs the fewest new queries
needs_query(X,t) :- stack_check(O,R,L,Rp,t), open_unstackable(O,R,L,Rp), asks(O,R,L,Rp,X).
needs_query(B,t) :- reach_check(B,_,Rb,_,_,t), open_blocks(B,Rb), unknown(B).
#minimize { 1,O : needs_query(O,t) }.
